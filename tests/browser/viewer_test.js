// The browser test's script (test_browser.cpp through viewer_harness.py): loaded by viewer.html
// with ?test=/__test__/viewer_test.js, it drives the page through window.pano and posts:
//   /__result__/<model id>-light<NN>.rgba   the canvas (RGBA, row 0 at the top) in the flat view
//       at exposure 1 for each held-out light (NN: its index in heldout.json; directional and
//       point) and each model the page offers;
//   /__done__   {models, width, height, controls: {name: bytes changed}, fps: [...], errors}.
// URL parameters: fps=SECONDS (measure each model's frames/s, 0: not), controls=0 (skip),
// basis=B (only the models of basis B).
'use strict';
(async function () {
  const P = window.pano;
  const q = new URLSearchParams(location.search);
  const post = (name, body) => fetch(name, { method: 'POST', body });
  const summary = { models: [], controls: {}, fps: [], errors: P.errors };
  try {
    await P.ready;
    P.pause();
    const sc = P.scene;
    summary.width = sc.size[0];
    summary.height = sc.size[1];
    for (const m of sc.models) {
      if (q.get('basis') && m.basis !== q.get('basis')) continue;
      await P.setModel(m.id);
      P.set({ view: 'flat', show: 'relit', exposure: 1 });
      const lights = [];
      for (const l of sc.lights) {
        if (l.type === 'point' && !sc.points) continue;
        P.set({ light: l, exposure: 1 });
        const name = `${m.id}-light${String(l.index).padStart(2, '0')}.rgba`;
        await post('/__result__/' + name, P.readPixels());
        lights.push({ index: l.index, type: l.type, file: name });
      }
      const entry = { id: m.id, label: m.label, folder: m.folder, basis: m.basis, bytes: m.bytes, lights };
      const secs = Number(q.get('fps') || 0);
      if (secs > 0) summary.fps.push({ id: m.id, label: m.label, bytes: m.bytes, ...P.benchmark(secs) });
      summary.models.push(entry);
    }
    // The truth view at the light's own exposure gives back its truth PNG (an sRGB texture decoded
    // and encoded again), and the look-around view looking level at the flat view's column x sees
    // that column: both for the C++ side to compare (the first model).
    {
      await P.setModel(sc.models[0].id);
      const l = sc.lights.find((x) => x.type === 'directional' && x.truth);
      await P.setHeldout(sc.lights.indexOf(l));
      P.set({ view: 'flat', show: 'truth', exposure: l.exposure });
      await post('/__result__/truth.rgba', P.readPixels());
      summary.truth = { index: l.index, file: l.truth.replace(/^(\.\.\/)+/, '') };
      P.set({ view: 'flat', show: 'relit', exposure: l.exposure });
      const flat = P.readPixels();
      // Looking level at yaw φ_x sees column x between the two middle rows: pick a bright,
      // smooth column so the check can fail.
      const W = sc.size[0], H = sc.size[1], px = (x, y, k) => flat[(y * W + x) * 4 + k];
      let best = 0, score = -1e9;
      for (let x = 0; x < W; ++x) {
        let a = 0, b = 0, d = 0;
        for (let k = 0; k < 3; ++k) { a += px(x, H / 2 - 1, k); b += px(x, H / 2, k); d += Math.abs(px(x, H / 2 - 1, k) - px(x, H / 2, k)); }
        if (Math.min(a, b) - 8 * d > score) { score = Math.min(a, b) - 8 * d; best = x; }
      }
      const yaw = 2 * Math.PI * (best + 0.5) / W - Math.PI;
      P.set({ view: 'look', yaw, pitch: 0, fov: 0.5 });
      const look = P.readPixels(), cw = P.state.look_w, ch = P.state.look_h;
      // The canvas centre lies between pixels (cw/2 − 1, cw/2) and rows (ch/2 − 1, ch/2).
      // The look view blends the two rows' linear values before encoding them.
      const lin = (q) => { const v = q / 255; return v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4); };
      const enc = (v) => 255 * (v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055);
      const c = [0, 1, 2].map((k) => enc((lin(look[((ch / 2 - 1) * cw + cw / 2 - 1) * 4 + k]) + lin(look[((ch / 2 - 1) * cw + cw / 2) * 4 + k]) +
        lin(look[((ch / 2) * cw + cw / 2 - 1) * 4 + k]) + lin(look[((ch / 2) * cw + cw / 2) * 4 + k])) / 4));
      const f = [0, 1, 2].map((k) => enc((lin(px(best, H / 2 - 1, k)) + lin(px(best, H / 2, k))) / 2));
      summary.look_centre = { column: best, look: c, flat: f };
      P.set({ view: 'flat', yaw: 0, pitch: 0, fov: 60, exposure: 1 });
    }
    if (q.get('controls') !== '0') {
      // Every control changes the image: the canvas before and after each, bytes that differ.
      const diff = (a, b) => { let n = 0; for (let i = 0; i < a.length; ++i) n += a[i] !== b[i]; return n; };
      const check = async (name, act) => {
        const before = P.readPixels();
        await act();
        summary.controls[name] = diff(before, P.readPixels());
      };
      const $ = (id) => document.getElementById(id);
      const fire = (el, type) => el.dispatchEvent(new Event(type, { bubbles: true }));
      const dirs = sc.lights.map((l, i) => [l, i]).filter(([l]) => l.type === 'directional');
      await P.setModel(sc.models[0].id);
      await P.setHeldout(dirs[0][1]);
      P.set({ view: 'flat', show: 'relit' });
      const pointer = (el, type, x, y) => {
        const r = el.getBoundingClientRect();
        el.dispatchEvent(new PointerEvent(type, { bubbles: true, clientX: r.left + x * r.width, clientY: r.top + y * r.height }));
      };
      await check('sun drag on the panorama', () => {
        pointer($('c'), 'pointerdown', 0.3, 0.3); pointer($('c'), 'pointermove', 0.7, 0.2); pointer($('c'), 'pointerup', 0.7, 0.2);
      });
      await check('sun drag on the sky dome', () => {
        pointer($('dome'), 'pointerdown', 0.5, 0.2); pointer($('dome'), 'pointermove', 0.8, 0.5); pointer($('dome'), 'pointerup', 0.8, 0.5);
      });
      await check('point light placed on the panorama', () => {
        $('drag').value = 'point'; fire($('drag'), 'change');
        pointer($('c'), 'pointerdown', 0.55, 0.6); pointer($('c'), 'pointerup', 0.55, 0.6);
      });
      await check('point intensity', () => { $('pointPower').value = 2; fire($('pointPower'), 'input'); });
      $('drag').value = 'sun'; fire($('drag'), 'change');
      await check('held-out light button', async () => {
        $('light' + dirs[dirs.length > 1 ? 1 : 0][1]).click();
        await new Promise((r) => setTimeout(r, 200));
        while (P.state.heldout < 0) await new Promise((r) => setTimeout(r, 50));
      });
      await check('exposure', () => { $('exposure').value = Number($('exposure').value) + 1; fire($('exposure'), 'input'); });
      await check('show truth', () => { $('show').value = 'truth'; fire($('show'), 'change'); });
      await check('show error', () => { $('show').value = 'error'; fire($('show'), 'change'); });
      $('show').value = 'relit'; fire($('show'), 'change');
      if (sc.models.length > 1) {
        await check('model switch', async () => {
          $('model').value = sc.models[1].id; fire($('model'), 'change');
          while (P.state.model.id !== sc.models[1].id) await new Promise((r) => setTimeout(r, 50));
        });
      }
      await check('view: look around', () => { $('view').value = 'look'; fire($('view'), 'change'); });
      await check('look: drag to turn', () => {
        pointer($('c'), 'pointerdown', 0.5, 0.5); pointer($('c'), 'pointermove', 0.6, 0.55); pointer($('c'), 'pointerup', 0.6, 0.55);
      });
      if (PANO_SCENES.length > 1) {
        await check('scene switch', async () => {
          const want = (P.state.sceneIndex + 1) % PANO_SCENES.length;
          $('scene').value = want; fire($('scene'), 'change');
          await P.loading;
        });
      }
      await check('look: wheel to zoom', () => {
        const r = $('c').getBoundingClientRect();
        $('c').dispatchEvent(new WheelEvent('wheel', { bubbles: true, cancelable: true, deltaY: 300, clientX: r.left + r.width / 2, clientY: r.top + r.height / 2 }));
      });
    }
  } catch (e) {
    P.errors.push('test: ' + (e && e.stack || e));
  }
  await post('/__done__', JSON.stringify(summary));
})();
