// The browser test's script (test_browser.cpp through viewer_harness.py): loaded by viewer.html
// with ?test=/__test__/viewer_test.js, it drives the page through window.pano and posts:
//   /__result__/<model id>-light<NN>.rgba   the canvas (RGBA, row 0 at the top) in the flat view
//       at exposure 1 for each held-out light (NN: its index in heldout.json; directional and
//       point) and each model the page offers;
//   /__done__   {models, width, height, controls: {name: bytes changed}, fps: [...], errors}.
// URL parameters: fps=SECONDS (measure each model's frames/s, 0: not), controls=0 (skip).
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
      const entry = { id: m.id, label: m.label, folder: m.folder, bytes: m.bytes, lights };
      const secs = Number(q.get('fps') || 0);
      if (secs > 0) summary.fps.push({ id: m.id, label: m.label, bytes: m.bytes, ...P.benchmark(secs) });
      summary.models.push(entry);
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
