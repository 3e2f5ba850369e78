// panorelight viewer (report/viewer.hpp): relights the report's u8 packs in a WebGL2 fragment
// shader at full resolution. Plain JavaScript, no build step, nothing from the network.
// The GLSL snippets (SH, grid taps, light) come from PANO_GLSL (viewer/shaders.js, written by
// pano-report from the C++ snippet functions pano-glview uses). The model files are decoded
// here as stored (PNG: inflate and unfilter, 8 or 16 bits, no colour conversion) and uploaded as
// integer textures; the shaders decode them exactly as the CPU relighters do:
//   SH u8:   C_i = bias + scale · (q / 255) per map; I = Σ_i C_i Y_i(L) · colour · intensity;
//            a point light at S: L = S − P per pixel (P: the bake's intersection map),
//            I = Σ_i C_i Y_i(L̂) · intensity · falloff(|L|) · colour (light_glsl's point_light_at)
//   cpca u8: B'_f(l) = sign(y) y² M_f, y = (q − 127) / 127 (bases.png, in its byte order);
//            b_j = Σ_taps w B'_{c·(t+1)+j}; s = b_t + Σ_j (q_j / 255) b_j;
//            I = colour_scale · sRGB⁻¹(colour) · s · colour · intensity
//            a point light: the taps at L̂ per pixel, s = Σ_taps w (b_t + Σ_j (q_j / 255) b_j),
//            times intensity · falloff(|L|)
//   vis u8:  brdf_cos_of(surface, L) · V(p, L) · colour · intensity (grid_visibility over the
//            grid's taps and the pixel's lit bits, as gl/vis_gl.cpp) + the indirect cpca pack;
//            direct.bin (zstd) comes as PNGs of its values' bytes (report/viewer.hpp)
//   traced u8 (the sun only): brdf_cos_of(surface, L) · V(o) · colour · intensity + the indirect
//            cpca pack, V from an orthographic depth map of the occluder proxy rendered each
//            frame (proxy_caster_glsl's alpha test, proxy_shadow_glsl's sun_lit, fitted to the
//            receivers as gl/traced_gl.cpp render_sun); P and the shadow-ray origin o computed
//            here from direct.bin's depth (bake/ray_origin.hpp ray_start, in double); a point
//            light: point_light_at, V from a distance cube of the proxy (6 renders a frame,
//            proxy_shadow_glsl's cube_lit) as gl/traced_gl.cpp render_cube
// then + emissive, × exposure, clamped sRGB encoding (as pano-relight's PNG previews). These are
// the models' own point-light paths (pano-relight --point-model seed), not the near-field model.
// A small API for tests and scripts: window.pano (ready, set, setModel, render, readPixels,
// benchmark, errors).
'use strict';
(function () {
  const $ = (id) => document.getElementById(id);
  const msg = (t) => { $('msg').textContent = t; };
  const errors = [];
  const api = { errors };
  window.pano = api;
  window.addEventListener('error', (e) => errors.push(String(e.message)));
  window.addEventListener('unhandledrejection', (e) => errors.push(String(e.reason)));

  if (location.protocol === 'file:') {
    const dir = decodeURIComponent(location.pathname.replace(/\/[^/]*$/, '')) || '.';
    msg('This page was opened from file://, where browsers do not let it load its model ' +
        'textures. Serve the report folder and open it over http:\n' +
        '  python3 -m http.server -d ' + dir + '\n' +
        'then open http://localhost:8000/viewer.html');
    api.ready = Promise.reject(new Error('opened from file://'));
    api.ready.catch(() => {});
    return;
  }

  // ---- PNG decoding (8/16-bit grey, RGB, RGBA; not interlaced), values as stored -------------
  async function decodePng(buf, name) {
    const u8 = new Uint8Array(buf), dv = new DataView(buf);
    const sig = [137, 80, 78, 71, 13, 10, 26, 10];
    for (let i = 0; i < 8; ++i) if (u8[i] !== sig[i]) throw new Error(name + ': not a PNG');
    let off = 8, w = 0, h = 0, bits = 0, type = -1;
    const idat = [];
    while (off + 8 <= u8.length) {
      const len = dv.getUint32(off);
      const t = String.fromCharCode(u8[off + 4], u8[off + 5], u8[off + 6], u8[off + 7]);
      if (t === 'IHDR') {
        w = dv.getUint32(off + 8); h = dv.getUint32(off + 12);
        bits = u8[off + 16]; type = u8[off + 17];
        if (u8[off + 20] !== 0) throw new Error(name + ': interlaced PNG');
      } else if (t === 'IDAT') {
        idat.push(u8.subarray(off + 8, off + 8 + len));
      } else if (t === 'IEND') {
        break;
      }
      off += 12 + len;
    }
    const nch = { 0: 1, 2: 3, 4: 2, 6: 4 }[type];
    if (!nch || (bits !== 8 && bits !== 16)) throw new Error(name + ': PNG type ' + type + '/' + bits);
    const stream = new Blob(idat).stream().pipeThrough(new DecompressionStream('deflate'));
    const raw = new Uint8Array(await new Response(stream).arrayBuffer());
    const bpp = nch * bits / 8, stride = w * bpp;
    if (raw.length < h * (stride + 1)) throw new Error(name + ': truncated PNG data');
    const out = new Uint8Array(h * stride);
    for (let y = 0; y < h; ++y) {
      const f = raw[y * (stride + 1)], src = y * (stride + 1) + 1, dst = y * stride;
      for (let x = 0; x < stride; ++x) {
        const a = x >= bpp ? out[dst + x - bpp] : 0;
        const b = y > 0 ? out[dst - stride + x] : 0;
        const c = x >= bpp && y > 0 ? out[dst - stride + x - bpp] : 0;
        let p = raw[src + x];
        if (f === 1) p += a;
        else if (f === 2) p += b;
        else if (f === 3) p += (a + b) >> 1;
        else if (f === 4) {
          const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c);
          p += pa <= pb && pa <= pc ? a : (pb <= pc ? b : c);
        } else if (f !== 0) throw new Error(name + ': PNG filter ' + f);
        out[dst + x] = p & 255;
      }
    }
    let data = out;
    if (bits === 16) {
      data = new Uint16Array(w * h * nch);
      for (let i = 0; i < data.length; ++i) data[i] = (out[2 * i] << 8) | out[2 * i + 1];
    }
    return { width: w, height: h, channels: nch, bits, data };
  }

  async function fetchBytes(url) {
    const r = await fetch(url);
    if (!r.ok) throw new Error(url + ': HTTP ' + r.status);
    return r.arrayBuffer();
  }

  // ---- GL helpers -------------------------------------------------------------------------------
  const canvas = $('c');
  const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: false });
  if (!gl) {
    msg('This browser has no WebGL2.');
    api.ready = Promise.reject(new Error('no WebGL2'));
    return;
  }
  if (!gl.getExtension('EXT_color_buffer_float')) errors.push('EXT_color_buffer_float missing');

  const VS = PANO_GLSL.header + 'void main() { vec2 p = vec2(float((gl_VertexID << 1) & 2), ' +
    'float(gl_VertexID & 2)); gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0); }\n';

  function program(fs, what, vs) {
    const mk = (type, src) => {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))
        throw new Error(what + ': ' + gl.getShaderInfoLog(s));
      return s;
    };
    const p = gl.createProgram();
    gl.attachShader(p, mk(gl.VERTEX_SHADER, vs || VS));
    gl.attachShader(p, mk(gl.FRAGMENT_SHADER, fs));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(what + ': ' + gl.getProgramInfoLog(p));
    const loc = {};
    p.u = (n) => (n in loc ? loc[n] : (loc[n] = gl.getUniformLocation(p, n)));
    return p;
  }

  function texture(target, setup) {
    const t = gl.createTexture();
    gl.bindTexture(target, t);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    setup();
    gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.texParameteri(target, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(target, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    return t;
  }
  const tex2d = (ifmt, w, h, fmt, type, data) =>
    texture(gl.TEXTURE_2D, () => gl.texImage2D(gl.TEXTURE_2D, 0, ifmt, w, h, 0, fmt, type, data));
  // A 1-D array of values as a 2-D texture of rows of `tw` (the values in their order).
  const TW = 4096;
  function linearTex(values, ifmt, fmt, type, Ctor) {
    const w = Math.min(TW, values.length), h = Math.ceil(values.length / w);
    const padded = new Ctor(w * h);
    padded.set(values);
    return { tex: tex2d(ifmt, w, h, fmt, type, padded), w };
  }
  function bind(prog, unit, name, target, tex) {
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(target, tex);
    gl.uniform1i(prog.u(name), unit);
  }

  // ---- shaders ----------------------------------------------------------------------------------
  // Pixel p of the panorama (row 0 at the top) is texel (p.x, H − 1 − p.y) of the relit target,
  // which the flat view shows upright.
  const common = PANO_GLSL.light + 'uniform int uH;\nuniform bool uHasEmissive;\n' +
    'uniform highp sampler2D uEmissive;\nuniform highp sampler2D uPoints;\n' +
    'uniform vec3 uDir;\nuniform vec3 uLC;\nout vec4 oColor;\n' +
    'ivec2 pano_pixel() { ivec2 f = ivec2(gl_FragCoord.xy); return ivec2(f.x, uH - 1 - f.y); }\n' +
    'vec3 emissive(ivec2 p) { return uHasEmissive ? texelFetch(uEmissive, p, 0).rgb : vec3(0.0); }\n';

  function shProgram(m) {
    const fs = PANO_GLSL.header + PANO_GLSL.sh[String(m.k)] + common +
      'uniform highp usampler2DArray uMaps;\nuniform vec3 uScale[SH_K];\nuniform vec3 uBias[SH_K];\n' +
      'vec3 coeff(ivec2 p, int i) {\n  vec3 q = vec3(texelFetch(uMaps, ivec3(p, i), 0).rgb);\n' +
      '  return uBias[i] + uScale[i] * (q / 255.0);\n}\n' +
      'void main() {\n  ivec2 p = pano_pixel();\n  float Y[SH_K];\n  vec3 v = vec3(0.0);\n' +
      '  if (uPoint == 1) {\n    vec4 P = texelFetch(uPoints, p, 0);\n    vec3 l;\n    float d, s;\n' +
      '    if (P.w > 0.5 && point_light_at(P.xyz, 1e-6, l, d, s)) {\n      sh_eval(l, Y);\n' +
      '      for (int i = 0; i < SH_K; ++i) v += coeff(p, i) * Y[i];\n      v *= s * uColor;\n    }\n' +
      '  } else {\n    sh_eval(uDir, Y);\n' +
      '    for (int i = 0; i < SH_K; ++i) v += coeff(p, i) * (Y[i] * uLC);\n  }\n' +
      '  oColor = vec4(v + emissive(p), 1.0);\n}\n';
    return program(fs, m.label);
  }

  // A cpca model's relight as `vec3 cpca_relight(ivec2 p)` (no emissive): its own constants
  // (C_*) and textures, so the vis basis can add it as its indirect light.
  function cpcaGlsl(m, basesW, codesW) {
    const T = m.terms, g = m.grid;
    return `const int C_T = ${T};\nconst int C_F = ${T + 1};\nconst int C_NPHI = ${g.n_phi};\n` +
      `const int C_NTHETA = ${g.n_theta};\nconst int C_N = ${g.n_phi * g.n_theta};\n` +
      `const bool C_HEMI = ${g.hemisphere ? 'true' : 'false'};\nconst int C_BW = ${basesW};\n` +
      `const int C_CW = ${codesW};\n` +
      'uniform highp usampler2D uCluster;\nuniform highp usampler2DArray uW;\n' +
      'uniform highp sampler2D uColour;\nuniform highp usampler2D uBases;\n' +
      'uniform highp sampler2D uCodes;\nuniform float uColourScale;\n' +
      'float basis(int f, int l) {\n  int i = f * C_N + l;\n' +
      '  float q = float(texelFetch(uBases, ivec2(i % C_BW, i / C_BW), 0).r);\n' +
      '  float M = texelFetch(uCodes, ivec2(f % C_CW, f / C_CW), 0).r;\n' +
      '  float y = (q - 127.0) / 127.0;\n  return y * abs(y) * M;\n}\n' +
      'float coeff(ivec2 p, int j) { return float(texelFetch(uW, ivec3(p, j / 4), 0)[j % 4]) / 255.0; }\n' +
      'vec3 cpca_relight(ivec2 p) {\n  int c = int(texelFetch(uCluster, p, 0).r);\n' +
      '  vec3 a = uColourScale * texelFetch(uColour, p, 0).rgb;\n  uvec4 idx;\n  vec4 w;\n' +
      '  if (uPoint == 1) {  // as cpca_relight.cpp add_point: per tap the dot, then the blend\n' +
      '    vec4 P = texelFetch(uPoints, p, 0);\n    vec3 l;\n    float d, sc;\n' +
      '    if (!(P.w > 0.5 && point_light_at(P.xyz, 1e-6, l, d, sc))) return vec3(0.0);\n' +
      '    ring_taps(l, C_HEMI, C_NPHI, C_NTHETA, idx, w);\n    float s = 0.0;\n' +
      '    for (int k = 0; k < 4; ++k) {\n      float v = basis(c * C_F + C_T, int(idx[k]));\n' +
      '      for (int j = 0; j < C_T; ++j) v += coeff(p, j) * basis(c * C_F + j, int(idx[k]));\n' +
      '      s += w[k] * v;\n    }\n' +
      '    return a * (s * sc) * uColor;\n  }\n' +
      '  ring_taps(uDir, C_HEMI, C_NPHI, C_NTHETA, idx, w);\n' +
      '  float b[C_F];\n  for (int j = 0; j < C_F; ++j) {\n    b[j] = 0.0;\n' +
      '    for (int k = 0; k < 4; ++k)\n      if (w[k] != 0.0) b[j] += w[k] * basis(c * C_F + j, int(idx[k]));\n  }\n' +
      '  float s = b[C_T];\n  for (int j = 0; j < C_T; ++j) s += coeff(p, j) * b[j];\n' +
      '  return a * s * uLC;\n}\n';
  }
  const cpcaMain = 'void main() {\n  ivec2 p = pano_pixel();\n  oColor = vec4(cpca_relight(p) + emissive(p), 1.0);\n}\n';
  function cpcaProgram(m, basesW, codesW) {
    return program(PANO_GLSL.header + PANO_GLSL.grid + common + cpcaGlsl(m, basesW, codesW) + cpcaMain, m.label);
  }

  // The vis basis (direct_vis.hpp, as gl/vis_gl.cpp): brdf_cos · V · light from the pixel's
  // surface and grid visibility bits (grid_visibility, shared), + the indirect cpca model.
  function visProgram(m, ind) {
    const g = m.grid;
    const fs = PANO_GLSL.header + PANO_GLSL.grid + PANO_GLSL.brdf + common +
      `const int V_NPHI = ${g.n_phi};\nconst int V_NTHETA = ${g.n_theta};\n` +
      `const bool V_HEMI = ${g.hemisphere ? 'true' : 'false'};\nconst uint V_B = ${m.bytes_per_pixel}u;\n` +
      `const int V_W = ${W};\nconst int V_BW = ${ind.bitsW};\nconst int V_DW = ${ind.dirsW};\n` +
      'uniform highp sampler2DArray uSurf;\nuniform highp usampler2D uBits;\nuniform highp sampler2D uGridDirs;\n' +
      'bool lit_bit(ivec2 p, uint l) {  // byte p·B + l/8 of direct.bin\'s bits, bit l mod 8\n' +
      '  uint i = uint(p.y * V_W + p.x) * V_B + (l >> 3u), wi = i >> 2u;\n' +
      '  uint t = texelFetch(uBits, ivec2(int(wi % uint(V_BW)), int(wi / uint(V_BW))), 0).r;\n' +
      '  return ((t >> ((i & 3u) * 8u + (l & 7u))) & 1u) != 0u;\n}\n' +
      'vec3 grid_dir(uint l) { return texelFetch(uGridDirs, ivec2(int(l % uint(V_DW)), int(l / uint(V_DW))), 0).rgb; }\n' +
      PANO_GLSL.visibility +
      (ind.cpca ? cpcaGlsl(m.indirect, ind.cpca.basesW, ind.cpca.codesW) : 'vec3 cpca_relight(ivec2 p) { return vec3(0.0); }\n') +
      'vec3 vis_direct(ivec2 p) {\n  vec4 s0 = texelFetch(uSurf, ivec3(p, 0), 0);\n' +
      '  if (!(s0.w > 0.5)) return vec3(0.0);  // a miss pixel: no direct light\n' +
      '  vec4 s1 = texelFetch(uSurf, ivec3(p, 1), 0), s2 = texelFetch(uSurf, ivec3(p, 2), 0);\n' +
      '  vec4 s3 = texelFetch(uSurf, ivec3(p, 3), 0), s4 = texelFetch(uSurf, ivec3(p, 4), 0);\n' +
      '  vec3 n = s0.xyz, ng = s1.xyz, v = s2.xyz;\n  uvec4 ti;\n  vec4 tw;\n' +
      '  if (uPoint == 0) {\n    ring_taps(uDir, V_HEMI, V_NPHI, V_NTHETA, ti, tw);\n' +
      '    float vis = grid_visibility(p, n, ng, uDir, ti, tw);\n' +
      '    return vis > 0.0 ? (brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, uDir) * vis) * uLC : vec3(0.0);\n  }\n' +
      '  vec4 P = texelFetch(uPoints, p, 0);\n  vec3 u;\n  float r, sc;\n' +
      '  if (P.w > 0.5 && point_light_at(P.xyz, 1e-6, u, r, sc) && sc != 0.0) {\n' +
      '    ring_taps(u, V_HEMI, V_NPHI, V_NTHETA, ti, tw);\n    float vis = grid_visibility(p, n, ng, u, ti, tw);\n' +
      '    if (vis > 0.0) return brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, u) * vis * uColor * sc;\n  }\n' +
      '  return vec3(0.0);\n}\n' +
      'void main() {\n  ivec2 p = pano_pixel();\n  oColor = vec4(vis_direct(p) + cpca_relight(p) + emissive(p), 1.0);\n}\n';
    return program(fs, m.label);
  }

  // The traced basis (direct_vis.hpp, as gl/traced_gl.cpp): brdf_cos · V · light with V from the
  // proxy's sun map or distance cube (proxy_shadow_glsl's sun_lit, cube_lit at the shadow-ray
  // origin), + the indirect cpca model.
  function tracedProgram(m, ind) {
    const fs = PANO_GLSL.header + PANO_GLSL.grid + PANO_GLSL.brdf + common + PANO_GLSL.proxy_shadow +
      (ind.cpca ? cpcaGlsl(m.indirect, ind.cpca.basesW, ind.cpca.codesW) : 'vec3 cpca_relight(ivec2 p) { return vec3(0.0); }\n') +
      'uniform highp sampler2DArray uSurf;\nuniform highp sampler2DArray uPO;  // layer 0: P, layer 1: o\n' +
      'uniform highp sampler2D uSun;\nuniform highp samplerCube uCube;\n' +
      'vec3 traced_direct(ivec2 p) {\n  vec4 s0 = texelFetch(uSurf, ivec3(p, 0), 0);\n' +
      '  if (!(s0.w > 0.5)) return vec3(0.0);  // a miss pixel: no direct light\n' +
      '  vec4 s1 = texelFetch(uSurf, ivec3(p, 1), 0), s2 = texelFetch(uSurf, ivec3(p, 2), 0);\n' +
      '  vec4 s3 = texelFetch(uSurf, ivec3(p, 3), 0), s4 = texelFetch(uSurf, ivec3(p, 4), 0);\n' +
      '  vec3 n = s0.xyz, ng = s1.xyz, v = s2.xyz, o = texelFetch(uPO, ivec3(p, 1), 0).xyz;\n' +
      '  if (uPoint == 0) {\n' +
      '    if (!faces_light(n, ng, uDir) || !sun_lit(uSun, o, ng)) return vec3(0.0);\n' +
      '    return brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, uDir) * uLC;\n  }\n' +
      '  vec3 P = texelFetch(uPO, ivec3(p, 0), 0).xyz, l;\n  float dist, sc;\n' +
      '  if (!point_light_at(P, 1e-6, l, dist, sc)) return vec3(0.0);\n' +
      '  if (!(sc > 0.0) || !faces_light(n, ng, l) || !cube_lit(uCube, o, ng, uLightPos)) return vec3(0.0);\n' +
      '  return brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, l) * sc * uColor;\n}\n' +
      'void main() {\n  ivec2 p = pano_pixel();\n' +
      '  oColor = vec4(traced_direct(p) + cpca_relight(p) + emissive(p), 1.0);\n}\n';
    return program(fs, m.label);
  }
  // The proxy rasterised into the sun's depth map; masked triangles alpha-tested (proxy_caster_glsl).
  // The cube's faces write the distance to the light (the sun map: its depth only).
  const casterVs = PANO_GLSL.header + 'layout(location = 0) in vec3 aPos;\nlayout(location = 1) in vec3 aUvA;\n' +
    'uniform mat4 uMat;\nout vec3 vWorld;\nout vec3 vUvA;\n' +
    'void main() { vWorld = aPos; vUvA = aUvA; gl_Position = uMat * vec4(aPos, 1.0); }\n';
  const casterFs = PANO_GLSL.header + PANO_GLSL.proxy_caster + 'uniform highp sampler2D uMask;\nin vec3 vWorld;\n' +
    'in vec3 vUvA;\nout float oDist;\n' +
    'void main() { if (caster_discards(uMask, vUvA)) discard; oDist = length(vWorld - uCasterFrom); }\n';

  // glm's perspective and lookAt (right-handed, depth −1..1), column-major, as traced_gl.cpp's.
  function perspective(fovy, aspect, n, f) {
    const t = Math.tan(fovy / 2), M = new Float32Array(16);
    M[0] = 1 / (aspect * t); M[5] = 1 / t; M[10] = -(f + n) / (f - n); M[11] = -1; M[14] = -(2 * f * n) / (f - n);
    return M;
  }
  function lookAt(e, c, up) {
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const f = norm([c[0] - e[0], c[1] - e[1], c[2] - e[2]]), s = norm(cross(f, up)), u = cross(s, f);
    return [s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, -dot(s, e), -dot(u, e), dot(f, e), 1];
  }
  function mul4(a, b) {  // a · b, column-major
    const r = new Float32Array(16);
    for (let c = 0; c < 4; ++c)
      for (let k = 0; k < 4; ++k) {
        let v = 0;
        for (let i = 0; i < 4; ++i) v += a[i * 4 + k] * b[c * 4 + i];
        r[c * 4 + k] = v;
      }
    return r;
  }

  // The sun map's frame for unit L (toward the light), as gl/traced_gl.cpp render_sun: an
  // orthographic box around the receivers (u, v across, w toward the light, out to the proxy's
  // bounds), margins for the normal offset; world → clip as a column-major matrix.
  function sunFrame(L, recv, lo, hi, size, normalOffset) {
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const w = norm(L), a = Math.abs(w[1]) < 0.9 ? [0, 1, 0] : [1, 0, 0];
    const u = norm(cross(a, w)), v = cross(w, u);
    let u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300, w0 = 1e300, w1 = -1e300;
    for (let i = 0; i < recv.length; i += 3) {
      const x = recv[i] * u[0] + recv[i + 1] * u[1] + recv[i + 2] * u[2];
      const y = recv[i] * v[0] + recv[i + 1] * v[1] + recv[i + 2] * v[2];
      const z = recv[i] * w[0] + recv[i + 1] * w[1] + recv[i + 2] * w[2];
      u0 = Math.min(u0, x); u1 = Math.max(u1, x); v0 = Math.min(v0, y); v1 = Math.max(v1, y);
      w0 = Math.min(w0, z); w1 = Math.max(w1, z);
    }
    for (let k = 0; k < 8; ++k)
      w1 = Math.max(w1, dot([k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]], w));
    if (!recv.length) { u0 = v0 = w0 = -1; u1 = v1 = w1 = 1; }
    const ext = Math.max(u1 - u0, v1 - v0, 1e-3), pad = ext * (normalOffset + 4.0) / size;
    u0 -= pad; u1 += pad; v0 -= pad; v1 += pad;
    const du = Math.max(u1 - u0, 1e-3), dv = Math.max(v1 - v0, 1e-3), texel = Math.max(du, dv) / size;
    w0 -= 4 * texel + 1e-4 * ext; w1 += 4 * texel + 1e-4 * ext;
    const dw = w1 - w0, M = new Float32Array(16);
    for (let c = 0; c < 3; ++c) { M[c * 4] = 2 * u[c] / du; M[c * 4 + 1] = 2 * v[c] / dv; M[c * 4 + 2] = -2 * w[c] / dw; }
    M[12] = -2 * u0 / du - 1; M[13] = -2 * v0 / dv - 1; M[14] = 2 * w1 / dw - 1; M[15] = 1;
    return { M, texel, depth: dw };
  }

  // The display: the relit radiance (flat: as stored; look: a perspective view through the
  // panorama's mapping), the truth or their difference, × exposure, sRGB-encoded.
  const displayFs = PANO_GLSL.header +
    'uniform highp sampler2D uRelit;\nuniform highp sampler2D uTruth;\nuniform bool uHasTruth;\n' +
    'uniform int uShow;\nuniform float uExposure;\nuniform float uTruthExposure;\nuniform int uLook;\n' +
    'uniform int uMapping;\nuniform vec2 uSize;\nuniform vec3 uFwd;\nuniform vec3 uRight;\nuniform vec3 uUp;\n' +
    'uniform vec2 uTan;\nuniform vec2 uCanvas;\nout vec4 oColor;\n' +
    'float srgb(float v) { if (!(v > 0.0)) return 0.0; if (v <= 0.0031308) return 12.92 * v;\n' +
    '  return 1.055 * pow(v, 1.0 / 2.4) - 0.055; }\n' +
    'vec3 texel(highp sampler2D s, ivec2 t) { return texelFetch(s, t, 0).rgb; }\n' +
    'vec3 at(highp sampler2D s, vec2 xy) {  // bilinear, pixel centres at +0.5, x wraps\n' +
    '  vec2 f = xy - 0.5; vec2 i0 = floor(f); vec2 a = f - i0; int W = int(uSize.x), H = int(uSize.y);\n' +
    '  int x0 = int(i0.x), y0 = int(i0.y); int x1 = x0 + 1, y1 = min(y0 + 1, H - 1); y0 = max(y0, 0);\n' +
    '  x0 = (x0 % W + W) % W; x1 = (x1 % W + W) % W;\n' +
    '  return mix(mix(texel(s, ivec2(x0, y0)), texel(s, ivec2(x1, y0)), a.x),\n' +
    '             mix(texel(s, ivec2(x0, y1)), texel(s, ivec2(x1, y1)), a.x), a.y); }\n' +
    'void main() {\n  vec2 g = gl_FragCoord.xy;  // GL texel space: y up, the panorama upright\n' +
    '  if (uLook == 1) {\n' +
    '    vec2 n = 2.0 * gl_FragCoord.xy / uCanvas - 1.0;\n' +
    '    vec3 d = normalize(uFwd + n.x * uTan.x * uRight + n.y * uTan.y * uUp);\n' +
    '    float phi = atan(d.x, -d.z);\n    float py;\n' +
    '    if (uMapping == 1) py = uSize.y * 0.5 - d.y / length(d.xz) * uSize.x / (2.0 * 3.14159265358979);\n' +
    '    else py = (1.5707963267949 - asin(clamp(d.y, -1.0, 1.0))) * uSize.y / 3.14159265358979;\n' +
    '    if (py < 0.0 || py > uSize.y) { oColor = vec4(0.12, 0.12, 0.12, 1.0); return; }\n' +
    '    g = vec2((phi + 3.14159265358979) * uSize.x / (2.0 * 3.14159265358979), uSize.y - py);\n' +
    '  }\n' +
    '  vec3 r = uLook == 1 ? at(uRelit, g) : texel(uRelit, ivec2(g));\n' +
    '  vec3 t = uHasTruth ? (uLook == 1 ? at(uTruth, g) : texel(uTruth, ivec2(g))) / uTruthExposure : vec3(0.0);\n' +
    '  vec3 v = uShow == 0 ? r : (uShow == 1 ? t : 4.0 * abs(r - t));\n' +
    '  v *= uExposure;\n' +
    '  oColor = vec4(clamp(srgb(v.r), 0.0, 1.0), clamp(srgb(v.g), 0.0, 1.0), clamp(srgb(v.b), 0.0, 1.0), 1.0);\n}\n';

  // ---- state --------------------------------------------------------------------------------------
  const params = new URLSearchParams(location.search);
  const scenes = PANO_SCENES;
  const st = {
    scene: null, sceneIndex: Math.min(Number(params.get('scene') || 0), scenes.length - 1),
    model: null, view: 'flat', show: 'relit', exposure: 1, light: null, heldout: -1,
    yaw: 0, pitch: 0, fov: 60, running: true,  // fov: vertical, degrees
  };
  const models = {};  // id → {prog, draw}
  let relitTex = null, relitFb = null, emissiveTex = null, noEmissive = null, noPoints = null;
  let pointsTex = null, pointsData = null, truthBytes = null, truthTex = null, truthFor = -1;
  let display = null, W = 0, H = 0;

  function lightOf(l) {
    if (l.type === 'point')
      return { type: 'point', position: l.position, color: l.color || [1, 1, 1], intensity: l.intensity ?? 1, falloff: l.falloff ?? 0 };
    return { type: 'directional', direction: norm(l.direction), color: l.color || [1, 1, 1], intensity: l.intensity ?? 1 };
  }
  function sunDir(phi, e) {
    return [Math.sin(phi) * Math.cos(e), Math.sin(e), -Math.cos(phi) * Math.cos(e)];
  }
  const norm = (v) => { const l = Math.hypot(v[0], v[1], v[2]); return v.map((x) => x / l); };

  // A cpca pack's textures (its files under `prefix`) and the uniforms' setter.
  async function loadCpca(m, png, prefix) {
    const r = {};
    const cl = await png(prefix + 'cluster.png'), col = await png(prefix + 'colour.png');
    const bases = await png(prefix + 'bases.png');
    if (m.colour_transfer !== 'srgb') throw new Error('cpca colour transfer ' + m.colour_transfer);
    const nw = Math.ceil(m.terms / 4), wdata = new Uint8Array(W * H * 4 * nw);
    for (let i = 0; i < nw; ++i) {
      const w = await png(prefix + 'w' + String(i).padStart(2, '0') + '.png');
      wdata.set(w.data, i * W * H * 4);
    }
    r.cluster = tex2d(gl.R16UI, W, H, gl.RED_INTEGER, gl.UNSIGNED_SHORT, new Uint16Array(cl.data));
    r.colour = tex2d(gl.SRGB8, W, H, gl.RGB, gl.UNSIGNED_BYTE, col.data);
    r.w = texture(gl.TEXTURE_2D_ARRAY, () =>
      gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGBA8UI, W, H, nw, 0, gl.RGBA_INTEGER, gl.UNSIGNED_BYTE, wdata));
    const b = linearTex(bases.data, gl.R8UI, gl.RED_INTEGER, gl.UNSIGNED_BYTE, Uint8Array);
    const c = linearTex(m.function_codes, gl.R32F, gl.RED, gl.FLOAT, Float32Array);
    r.basesW = b.w; r.codesW = c.w;
    r.draw = (p) => {
      bind(p, 0, 'uCluster', gl.TEXTURE_2D, r.cluster);
      bind(p, 1, 'uW', gl.TEXTURE_2D_ARRAY, r.w);
      bind(p, 2, 'uColour', gl.TEXTURE_2D, r.colour);
      bind(p, 3, 'uBases', gl.TEXTURE_2D, b.tex);
      bind(p, 4, 'uCodes', gl.TEXTURE_2D, c.tex);
      gl.uniform1f(p.u('uColourScale'), m.colour_scale);
    };
    return r;
  }

  // direct.bin's surface (direct-surface.png's float32 bytes, 20 a pixel) as 5 RGBA32F layers.
  function surfaceTex(surf, label) {
    const P = W * H;
    if (surf.data.length < P * 80) throw new Error(label + ': direct-surface.png too small');
    const f = new Float32Array(surf.data.buffer, 0, P * 20), layers = new Float32Array(P * 20);
    for (let p = 0; p < P; ++p)
      for (let k = 0; k < 5; ++k)
        for (let c = 0; c < 4; ++c) layers[(k * P + p) * 4 + c] = f[p * 20 + k * 4 + c];
    return { f, tex: texture(gl.TEXTURE_2D_ARRAY, () =>
      gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGBA32F, W, H, 5, 0, gl.RGBA, gl.FLOAT, layers)) };
  }

  // The traced model: its surface, P and the shadow-ray origins (bake/ray_origin.hpp), the
  // proxy's buffers and masks, the sun map and its pass; the indirect cpca model.
  let casterProg = null;
  async function loadTraced(m, png, base) {
    const surf = surfaceTex(await png(m.direct.surface), m.label), dimg = await png(m.direct.depth);
    const P = W * H;
    if (dimg.data.length < P * 4) throw new Error(m.label + ': direct-depth.png too small');
    const depth = new Float32Array(dimg.data.buffer, 0, P), f = surf.f;
    // ray_start in double, as the bake: P = E + t·V, o = P + ε·N_g, ε = 1e-4f·max(t, 0.01f·diagonal).
    const E = m.eye, R = m.orientation, fr = Math.fround, cyl = st.scene.mapping === 'cylindrical';
    const ident = R.every((x, i) => x === (i % 4 === 0 ? 1 : 0));
    const e4 = fr(1e-4), minT = fr(fr(0.01) * m.diagonal);
    const po = new Float32Array(P * 8), recv = [];
    for (let y = 0; y < H; ++y)
      for (let x = 0; x < W; ++x) {
        const p = y * W + x;
        if (!(f[p * 20 + 3] > 0.5)) continue;
        const phi = 2.0 * Math.PI * (x + 0.5) / W - Math.PI;
        let d;
        if (cyl) {
          const h = (H / 2.0 - (y + 0.5)) * 2.0 * Math.PI / W, s = Math.sqrt(1.0 + h * h);
          d = [Math.sin(phi) / s, h / s, -Math.cos(phi) / s];
        } else {
          const e = Math.PI / 2 - Math.PI * (y + 0.5) / H;
          d = [Math.sin(phi) * Math.cos(e), Math.sin(e), -Math.cos(phi) * Math.cos(e)];
        }
        if (!ident) d = [0, 1, 2].map((r) => R[r] * d[0] + R[3 + r] * d[1] + R[6 + r] * d[2]);
        const t = depth[p], eps = fr(e4 * Math.max(t, minT));
        for (let c = 0; c < 3; ++c) {
          const q = E[c] + t * d[c];
          po[p * 4 + c] = q;
          po[(P + p) * 4 + c] = q + eps * f[p * 20 + 4 + c];
          recv.push(po[p * 4 + c]);
        }
        po[p * 4 + 3] = 1;
      }
    const poTex = texture(gl.TEXTURE_2D_ARRAY, () =>
      gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGBA32F, W, H, 2, 0, gl.RGBA, gl.FLOAT, po));
    // The proxy (plain little-endian arrays) and the bounds of it and the receivers.
    const px = m.proxy;
    const pos = new Float32Array(await fetchBytes(base + px.positions));
    const idx = new Uint32Array(await fetchBytes(base + px.indices));
    const mv = px.masked_vertices ? new Float32Array(await fetchBytes(base + px.masked_vertices)) : new Float32Array(0);
    const midx = px.masked_indices ? new Uint32Array(await fetchBytes(base + px.masked_indices)) : new Uint32Array(0);
    if (idx.length !== px.triangles * 3 || midx.length !== px.masked_triangles * 3) throw new Error(m.label + ': proxy sizes');
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    const grow = (a, stride) => {
      for (let i = 0; i + 2 < a.length; i += stride)
        for (let c = 0; c < 3; ++c) { lo[c] = Math.min(lo[c], a[i + c]); hi[c] = Math.max(hi[c], a[i + c]); }
    };
    grow(pos, 3); grow(mv, 6); grow(recv, 3);
    if (!(lo[0] <= hi[0])) { lo.fill(0); hi.fill(0); }
    const vao = (data, stride, indices) => {
      const a = gl.createVertexArray();
      gl.bindVertexArray(a);
      gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(0);
      gl.vertexAttribPointer(0, 3, gl.FLOAT, false, stride, 0);
      if (stride > 12) { gl.enableVertexAttribArray(1); gl.vertexAttribPointer(1, 3, gl.FLOAT, false, stride, 12); }
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
      gl.bindVertexArray(null);
      return a;
    };
    const opaque = idx.length ? vao(pos, 12, idx) : null, masked = midx.length ? vao(mv, 24, midx) : null;
    const wrap = { clamp: gl.CLAMP_TO_EDGE, mirror: gl.MIRRORED_REPEAT, repeat: gl.REPEAT };
    const masks = [];
    for (const k of px.masks) {
      const img = await png(k.file);
      if (img.width !== k.width || img.height !== k.height || img.channels !== 1 || img.bits !== 8) throw new Error(k.file + ': not the mask');
      const t = tex2d(gl.R8, k.width, k.height, gl.RED, gl.UNSIGNED_BYTE, img.data);
      const filt = k.nearest ? gl.NEAREST : gl.LINEAR;
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filt);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filt);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, wrap[k.wrap_s]);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, wrap[k.wrap_t]);
      masks.push(t);
    }
    // The sun's depth map: GL's size unless the browser's limit (or ?sunmap=N) is smaller.
    const S = Math.min(m.shadow.sun_map, gl.getParameter(gl.MAX_TEXTURE_SIZE), Number(params.get('sunmap') || Infinity));
    const sun = tex2d(gl.DEPTH_COMPONENT32F, S, S, gl.DEPTH_COMPONENT, gl.FLOAT, null);
    const sunFb = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, sunFb);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.TEXTURE_2D, sun, 0);
    gl.drawBuffers([gl.NONE]);
    gl.readBuffer(gl.NONE);
    if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) throw new Error('sun map framebuffer incomplete');
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    if (!casterProg) casterProg = program(casterFs, 'shadow caster', casterVs);
    const clampExt = gl.getExtension('EXT_depth_clamp');
    const ind = { cpca: m.indirect ? await loadCpca(m.indirect, png, 'indirect/') : null };
    const noMask = masks[0] || tex2d(gl.R8, 1, 1, gl.RED, gl.UNSIGNED_BYTE, new Uint8Array([255]));
    const normalOffset = Math.fround(m.shadow.normal_offset);
    let frame = null, frameFor = '';
    const r = { sunMapSize: S, prog: tracedProgram(m, ind) };
    // A point light's cube: R32F distances |x − S| a face (OpenGL's faces, the look-at frames of
    // traced_gl.cpp render_cube) over a depth buffer.
    const C = Math.min(m.shadow.cube_map, gl.getParameter(gl.MAX_CUBE_MAP_TEXTURE_SIZE), Number(params.get('cubemap') || Infinity));
    r.cubeMapSize = C;
    const cube = texture(gl.TEXTURE_CUBE_MAP, () => {
      for (let f = 0; f < 6; ++f)
        gl.texImage2D(gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, gl.R32F, C, C, 0, gl.RED, gl.FLOAT, null);
    });
    const cubeFb = gl.createFramebuffer(), cubeDepth = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, cubeDepth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT32F, C, C);
    gl.bindFramebuffer(gl.FRAMEBUFFER, cubeFb);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, cubeDepth);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_CUBE_MAP_POSITIVE_X, cube, 0);
    if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) throw new Error('cube map framebuffer incomplete');
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    // The proxy with the caster's uMat = M: opaque, then masked per material.
    const drawProxy = (M) => {
      const c = casterProg;
      gl.useProgram(c);
      gl.uniformMatrix4fv(c.u('uMat'), false, M);
      gl.uniform1i(c.u('uMasked'), 0);
      if (opaque) {
        gl.bindVertexArray(opaque);
        gl.vertexAttrib3f(1, 0, 0, 1);
        gl.drawElements(gl.TRIANGLES, idx.length, gl.UNSIGNED_INT, 0);
      }
      if (masked) {
        gl.bindVertexArray(masked);
        gl.uniform1i(c.u('uMasked'), 1);
        for (const g of px.ranges) {
          const mat = px.materials[g.material];
          gl.uniform1f(c.u('uCutoff'), mat.cutoff);
          gl.uniform1i(c.u('uHasMask'), mat.mask >= 0 ? 1 : 0);
          bind(c, 0, 'uMask', gl.TEXTURE_2D, mat.mask >= 0 ? masks[mat.mask] : noMask);
          gl.drawElements(gl.TRIANGLES, g.count, gl.UNSIGNED_INT, g.first * 4);
        }
      }
      gl.bindVertexArray(null);
    };
    const fwd = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];
    const ups = [[0, -1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, -1, 0], [0, -1, 0]];
    r.prepare = (L) => {  // this frame's map: the sun's depth or the point light's cube
      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(gl.LESS);
      if (L.type === 'point') {
        const Sp = L.position.map(Math.fround);
        let far = 0;
        for (let k = 0; k < 8; ++k) {
          const c = [k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]];
          far = Math.max(far, Math.hypot(c[0] - L.position[0], c[1] - L.position[1], c[2] - L.position[2]));
        }
        far = Math.max(far * 1.01, 1e-2);
        const proj = perspective(Math.fround(Math.PI / 2), 1, Math.fround(Math.max(1e-5 * far, 1e-5)), Math.fround(far));
        gl.useProgram(casterProg);
        gl.uniform3fv(casterProg.u('uCasterFrom'), Sp);
        gl.bindFramebuffer(gl.FRAMEBUFFER, cubeFb);
        gl.viewport(0, 0, C, C);
        for (let f = 0; f < 6; ++f) {
          gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, cube, 0);
          gl.clearBufferfv(gl.COLOR, 0, [3.4028234663852886e38, 0, 0, 0]);
          gl.clearDepth(1);
          gl.clear(gl.DEPTH_BUFFER_BIT);
          drawProxy(mul4(proj, lookAt(Sp, [Sp[0] + fwd[f][0], Sp[1] + fwd[f][1], Sp[2] + fwd[f][2]], ups[f])));
        }
      } else {
        const key = L.direction.join(',');
        if (key !== frameFor) { frame = sunFrame(L.direction, recv, lo, hi, S, normalOffset); frameFor = key; }
        gl.bindFramebuffer(gl.FRAMEBUFFER, sunFb);
        gl.viewport(0, 0, S, S);
        gl.clearDepth(1);
        gl.clear(gl.DEPTH_BUFFER_BIT);
        if (clampExt) gl.enable(clampExt.DEPTH_CLAMP_EXT);
        drawProxy(frame.M);
        if (clampExt) gl.disable(clampExt.DEPTH_CLAMP_EXT);
      }
      gl.disable(gl.DEPTH_TEST);
    };
    r.draw = (p) => {
      if (ind.cpca) ind.cpca.draw(p);
      bind(p, 5, 'uSurf', gl.TEXTURE_2D_ARRAY, surf.tex);
      bind(p, 8, 'uPO', gl.TEXTURE_2D_ARRAY, poTex);
      bind(p, 9, 'uSun', gl.TEXTURE_2D, sun);
      bind(p, 10, 'uCube', gl.TEXTURE_CUBE_MAP, cube);
      gl.uniform1f(p.u('uCubeTexel'), 2 / C);
      if (frame) {
        gl.uniformMatrix4fv(p.u('uSunMat'), false, frame.M);
        gl.uniform1f(p.u('uSunTexel'), frame.texel);
        gl.uniform1f(p.u('uSunDepth'), frame.depth);
      }
      gl.uniform1f(p.u('uNormalOffset'), m.shadow.normal_offset);
      gl.uniform1f(p.u('uDepthBias'), m.shadow.depth_bias);
    };
    return r;
  }

  async function loadModel(m) {
    if (models[m.id]) return models[m.id];
    const base = st.scene.base + m.id + '/';
    const png = async (name) => decodePng(await fetchBytes(base + name), base + name);
    const rec = {};
    if (m.basis === 'sh') {
      const files = [...new Set(m.maps.map((x) => x.file))];
      const imgs = {};
      for (const f of files) imgs[f] = await png(f);
      const k = m.k, data = new Uint8Array(W * H * 3 * k);
      const scale = new Float32Array(3 * k), bias = new Float32Array(3 * k);
      m.maps.forEach((mp, s) => {
        const img = imgs[mp.file], i = Math.floor(s / 3), c = s % 3;
        if (img.width !== W || img.height !== H || img.bits !== 8) throw new Error(mp.file + ': not a ' + W + 'x' + H + ' u8 map');
        scale[s] = mp.scale; bias[s] = mp.bias;
        const n = W * H, nc = img.channels;
        for (let p = 0; p < n; ++p) data[(i * n + p) * 3 + c] = img.data[p * nc + mp.channel];
      });
      rec.maps = texture(gl.TEXTURE_2D_ARRAY, () =>
        gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGB8UI, W, H, k, 0, gl.RGB_INTEGER, gl.UNSIGNED_BYTE, data));
      rec.prog = shProgram(m);
      rec.draw = (p) => {
        bind(p, 0, 'uMaps', gl.TEXTURE_2D_ARRAY, rec.maps);
        gl.uniform3fv(p.u('uScale'), scale);
        gl.uniform3fv(p.u('uBias'), bias);
      };
    } else if (m.basis === 'cpca') {
      const c = await loadCpca(m, png, '');
      rec.prog = cpcaProgram(m, c.basesW, c.codesW);
      rec.draw = c.draw;
    } else if (m.basis === 'traced') {
      Object.assign(rec, await loadTraced(m, png, base));
    } else {
      const bits = await png(m.direct.bits), surf = await png(m.direct.surface);
      const P = W * H, B = m.bytes_per_pixel;
      if (bits.data.length < P * B || surf.data.length < P * 80) throw new Error(m.label + ': direct PNGs too small');
      // The bits as 32-bit little-endian words, 4096 a row (the bytes in their order).
      const words = new Uint32Array(bits.data.buffer, 0, Math.floor(bits.data.length / 4));
      const bitsW = 4096, bw = new Uint32Array(bitsW * Math.ceil(words.length / bitsW));
      bw.set(words);
      rec.bits = tex2d(gl.R32UI, bitsW, bw.length / bitsW, gl.RED_INTEGER, gl.UNSIGNED_INT, bw);
      const f = new Float32Array(surf.data.buffer, 0, P * 20), layers = new Float32Array(P * 20);
      for (let p = 0; p < P; ++p)
        for (let k = 0; k < 5; ++k)
          for (let c = 0; c < 4; ++c) layers[(k * P + p) * 4 + c] = f[p * 20 + k * 4 + c];
      rec.surf = texture(gl.TEXTURE_2D_ARRAY, () =>
        gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGBA32F, W, H, 5, 0, gl.RGBA, gl.FLOAT, layers));
      const N = m.dirs.length / 3, dirsW = Math.min(N, 4096), dh = Math.ceil(N / dirsW);
      const dirs = new Float32Array(dirsW * dh * 3);
      dirs.set(m.dirs);
      rec.dirs = tex2d(gl.RGB32F, dirsW, dh, gl.RGB, gl.FLOAT, dirs);
      const ind = { bitsW, dirsW, cpca: m.indirect ? await loadCpca(m.indirect, png, 'indirect/') : null };
      rec.prog = visProgram(m, ind);
      rec.draw = (p) => {
        if (ind.cpca) ind.cpca.draw(p);
        bind(p, 5, 'uSurf', gl.TEXTURE_2D_ARRAY, rec.surf);
        bind(p, 8, 'uBits', gl.TEXTURE_2D, rec.bits);
        bind(p, 9, 'uGridDirs', gl.TEXTURE_2D, rec.dirs);
      };
    }
    models[m.id] = rec;
    return rec;
  }

  async function loadScene(i) {
    const s = scenes[i];
    const base = s.dir + '/';
    const r = await fetch(base + 'viewer.json');
    if (!r.ok) throw new Error(base + 'viewer.json: HTTP ' + r.status);
    const v = await r.json();
    v.base = base;
    st.scene = v; st.sceneIndex = i;
    [W, H] = v.size;
    canvas.width = W; canvas.height = H;
    for (const k in models) delete models[k];
    relitTex = tex2d(gl.RGBA32F, W, H, gl.RGBA, gl.FLOAT, null);
    relitFb = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, relitFb);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, relitTex, 0);
    if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) throw new Error('float target incomplete');
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    emissiveTex = null;
    // Every sampler has a texture of its type: a zero float texel when the light has no emissive.
    if (!noEmissive) noEmissive = tex2d(gl.RGB32F, 1, 1, gl.RGB, gl.FLOAT, new Float32Array(3));
    if (!noPoints) noPoints = tex2d(gl.RGBA32F, 1, 1, gl.RGBA, gl.FLOAT, new Float32Array(4));
    pointsTex = null; pointsData = null;
    if (v.points) {
      pointsData = new Float32Array(await fetchBytes(base + v.points.file));
      if (pointsData.length !== W * H * 4) throw new Error(v.points.file + ': size');
      pointsTex = tex2d(gl.RGBA32F, W, H, gl.RGBA, gl.FLOAT, pointsData);
    }
    if (v.emissive) {
      const e = new Float32Array(await fetchBytes(base + v.emissive.file));
      if (e.length !== W * H * 3) throw new Error(v.emissive.file + ': size');
      emissiveTex = tex2d(gl.RGB32F, W, H, gl.RGB, gl.FLOAT, e);
    }
    truthTex = null; truthFor = -1; truthBytes = null;
    if (!display) display = program(displayFs, 'display');
    fillControls();
    if (!v.models.length) throw new Error('this scene has no u8 SH, cpca, vis or traced pack to show');
    const first = v.models.find((m) => m.id === params.get('model')) ||
      v.models.find((m) => m.recommended) || v.models[0];
    await setModel(first.id);
    // The URL may set the light: light=N (held-out light N of heldout.json) or sun=AZ,EL (degrees).
    const byIndex = v.lights.findIndex((l) => String(l.index) === params.get('light'));
    const l0 = byIndex >= 0 ? byIndex : v.lights.findIndex((l) => l.type === 'directional');
    if (params.get('sun')) {
      const [az, el] = params.get('sun').split(',').map(Number);
      setSun(az * Math.PI / 180, el * Math.PI / 180);
    } else if (l0 >= 0) {
      await setHeldout(l0);
    } else {
      setSun(0, 0.5);
    }
    // ... and the view: view=flat|look, yaw, pitch, fov (degrees), exposure, show=relit|truth|error.
    const num = (k) => (params.get(k) === null ? undefined : Number(params.get(k)));
    api.set({ view: params.get('view') || undefined, show: params.get('show') || undefined,
      exposure: num('exposure'), yaw: num('yaw') === undefined ? undefined : num('yaw') * Math.PI / 180,
      pitch: num('pitch') === undefined ? undefined : num('pitch') * Math.PI / 180, fov: num('fov') });
  }

  async function setModel(id) {
    const m = st.scene.models.find((x) => x.id === id);
    if (!m) throw new Error('no model ' + id);
    msg('loading ' + m.label + ' …');
    await loadModel(m);
    st.model = m;
    $('model').value = id;
    msg('');
    if (st.light) liveFigure();
    updateInfo();
  }

  async function setHeldout(i) {
    const l = st.scene.lights[i];
    st.heldout = i;
    st.light = lightOf(l);
    setExposure(l.exposure);
    if (l.truth && truthFor !== i) {
      const img = await decodePng(await fetchBytes(st.scene.base + l.truth), l.truth);
      // The truth PNG is sRGB at the light's exposure, row 0 at the top: flip into GL rows.
      if (img.width !== W || img.height !== H || img.channels !== 3 || img.bits !== 8)
        throw new Error(l.truth + ': not a ' + W + 'x' + H + ' RGB u8 image');
      const rows = new Uint8Array(W * H * 3), row = W * 3;
      for (let y = 0; y < H; ++y) rows.set(img.data.subarray(y * row, (y + 1) * row), (H - 1 - y) * row);
      truthTex = tex2d(gl.SRGB8, W, H, gl.RGB, gl.UNSIGNED_BYTE, rows);
      truthBytes = img.data;
      truthFor = i;
    }
    liveFigure();
    updateLights();
  }

  function setSun(phi, e) {
    st.light = { type: 'directional', direction: sunDir(phi, e), color: [1, 1, 1], intensity: 1 };
    st.heldout = -1;
    updateLights();
  }
  // A point light 0.25 m in front of the surface seen at panorama pixel (px, py), toward the eye.
  function placePoint(px, py) {
    if (!pointsData) return;
    const x = Math.min(W - 1, Math.max(0, Math.floor(px))), y = Math.min(H - 1, Math.max(0, Math.floor(py)));
    const i = (y * W + x) * 4;
    if (!(pointsData[i + 3] > 0.5)) return;  // nothing hit there
    const P = [pointsData[i], pointsData[i + 1], pointsData[i + 2]], E = st.scene.eye;
    const t = norm([E[0] - P[0], E[1] - P[1], E[2] - P[2]]);
    st.light = { type: 'point', position: P.map((v, c) => v + 0.25 * t[c]), color: [1, 1, 1],
      intensity: Math.pow(2, Number($('pointPower').value)), falloff: 0 };
    st.heldout = -1;
    updateLights();
  }
  function setExposure(e) {
    st.exposure = e;
    $('exposure').value = Math.log2(e);
    $('exposureValue').textContent = '×' + e.toPrecision(3);
  }

  // ---- drawing ------------------------------------------------------------------------------------
  // The flat view is the panorama's size; the look-around view 16:9 at its width.
  function fitCanvas() {
    const h = st.view === 'look' ? Math.round(W * 9 / 16) : H;
    if (canvas.width !== W || canvas.height !== h) { canvas.width = W; canvas.height = h; }
    st.look_w = W; st.look_h = h;
  }
  function render() {
    fitCanvas();
    const m = st.model, rec = models[m.id], p = rec.prog, L = st.light;
    if (rec.prepare) rec.prepare(L);
    gl.bindFramebuffer(gl.FRAMEBUFFER, relitFb);
    gl.viewport(0, 0, W, H);
    gl.useProgram(p);
    rec.draw(p);
    gl.uniform1i(p.u('uH'), H);
    const point = L.type === 'point';
    gl.uniform1i(p.u('uPoint'), point ? 1 : 0);
    gl.uniform3fv(p.u('uDir'), point ? [0, 0, 1] : L.direction);
    // Directional: colour · intensity in float, as the CPU relighters; point: light_glsl's.
    gl.uniform3f(p.u('uLC'), L.color[0] * L.intensity, L.color[1] * L.intensity, L.color[2] * L.intensity);
    gl.uniform3fv(p.u('uColor'), L.color);
    gl.uniform1f(p.u('uIntensity'), L.intensity);
    gl.uniform3fv(p.u('uLightPos'), point ? L.position : [0, 0, 0]);
    gl.uniform1i(p.u('uFalloff'), point ? L.falloff : 0);
    gl.uniform1f(p.u('uRange'), 0);
    gl.uniform1i(p.u('uSpot'), 0);
    gl.uniform1i(p.u('uRect'), 0);
    bind(p, 6, 'uPoints', gl.TEXTURE_2D, pointsTex || noPoints);
    gl.uniform1i(p.u('uHasEmissive'), emissiveTex ? 1 : 0);
    bind(p, 7, 'uEmissive', gl.TEXTURE_2D, emissiveTex || noEmissive);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, canvas.width, canvas.height);
    const d = display;
    gl.useProgram(d);
    bind(d, 0, 'uRelit', gl.TEXTURE_2D, relitTex);
    const truth = st.heldout >= 0 && truthFor === st.heldout && truthTex;
    if (truth) bind(d, 1, 'uTruth', gl.TEXTURE_2D, truthTex);
    else bind(d, 1, 'uTruth', gl.TEXTURE_2D, relitTex);
    gl.uniform1i(d.u('uHasTruth'), truth ? 1 : 0);
    gl.uniform1f(d.u('uTruthExposure'), truth ? st.scene.lights[st.heldout].exposure : 1);
    gl.uniform1i(d.u('uShow'), { relit: 0, truth: 1, error: 2 }[st.show]);
    gl.uniform1f(d.u('uExposure'), st.exposure);
    gl.uniform1i(d.u('uLook'), st.view === 'look' ? 1 : 0);
    gl.uniform1i(d.u('uMapping'), st.scene.mapping === 'cylindrical' ? 1 : 0);
    gl.uniform2f(d.u('uSize'), W, H);
    gl.uniform2f(d.u('uCanvas'), canvas.width, canvas.height);
    const cy = Math.cos(st.yaw), sy = Math.sin(st.yaw), cp = Math.cos(st.pitch), sp = Math.sin(st.pitch);
    gl.uniform3f(d.u('uFwd'), sy * cp, sp, -cy * cp);
    gl.uniform3f(d.u('uRight'), cy, 0, sy);
    gl.uniform3f(d.u('uUp'), -sy * sp, cp, cy * sp);
    const ty = Math.tan(st.fov * Math.PI / 360);
    gl.uniform2f(d.u('uTan'), ty * canvas.width / canvas.height, ty);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    const err = gl.getError();
    if (err !== gl.NO_ERROR) errors.push('GL error ' + err);
  }

  // The page's relit image at held-out light st.heldout (flat, its exposure) against its truth
  // PNG's bytes: PSNR in 8-bit sRGB units over every pixel.
  function liveFigure() {
    st.live = null;
    if (st.heldout < 0 || !truthBytes || truthFor !== st.heldout) return;
    const keep = { view: st.view, show: st.show, exposure: st.exposure };
    Object.assign(st, { view: 'flat', show: 'relit', exposure: st.scene.lights[st.heldout].exposure });
    const px = readPixels();
    Object.assign(st, keep);
    let se = 0;
    for (let p = 0; p < W * H; ++p)
      for (let c = 0; c < 3; ++c) { const d = px[p * 4 + c] - truthBytes[p * 3 + c]; se += d * d; }
    const mse = se / (W * H * 3) / (255 * 255);
    st.live = mse > 0 ? 10 * Math.log10(1 / mse) : Infinity;
  }

  // The canvas as RGBA bytes, row 0 at the top (read right after drawing).
  function readPixels() {
    render();
    const px = new Uint8Array(canvas.width * canvas.height * 4), out = new Uint8Array(px.length);
    gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const row = canvas.width * 4;
    for (let y = 0; y < canvas.height; ++y) out.set(px.subarray((canvas.height - 1 - y) * row, (canvas.height - y) * row), y * row);
    return out;
  }

  // Frames/s of relight + display at full resolution, each frame finished (a 1-pixel read).
  function benchmark(seconds) {
    const one = new Uint8Array(4);
    render(); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, one);
    let frames = 0;
    const t0 = performance.now();
    let t = t0;
    while (t - t0 < seconds * 1000 || frames < 3) {
      render();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, one);
      ++frames;
      t = performance.now();
    }
    return { frames, seconds: (t - t0) / 1000, fps: frames / ((t - t0) / 1000), width: W, height: H };
  }

  let fpsFrames = 0, fpsT0 = performance.now();
  function loop() {
    if (!st.running) return;
    render();
    ++fpsFrames;
    const t = performance.now();
    if (t - fpsT0 > 1000) {
      $('fps').textContent = (fpsFrames * 1000 / (t - fpsT0)).toFixed(1) + ' fps (' + W + 'x' + H + ')';
      fpsFrames = 0; fpsT0 = t;
    }
    requestAnimationFrame(loop);
  }

  // ---- controls -----------------------------------------------------------------------------------
  const fmtBytes = (b) => (b >= 1e6 ? (b / 1e6).toFixed(2) + ' MB' : (b / 1e3).toFixed(1) + ' kB');
  function fillControls() {
    const sc = $('scene');
    sc.innerHTML = '';
    scenes.forEach((s, i) => sc.add(new Option(s.scene, i)));
    sc.value = st.sceneIndex;
    const ms = $('model');
    ms.innerHTML = '';
    for (const m of st.scene.models) {
      const tag = m.recommended ? ' (recommended)' : (m.main ? ' (main pack)' : '');
      ms.add(new Option(m.label + tag + ' · ' + fmtBytes(m.bytes), m.id));
    }
    const lb = $('lights');
    lb.innerHTML = 'held-out lights: ';
    st.scene.lights.forEach((l, i) => {
      if (l.type === 'point' && !pointsTex) return;
      const b = document.createElement('button');
      b.textContent = (l.name || ('light ' + l.index)) + (l.type === 'point' ? ' (point)' : '');
      b.id = 'light' + i;
      b.onclick = () => setHeldout(i).catch(fail);
      lb.appendChild(b);
    });
    if (st.scene.notes.length) lb.append(' · ' + st.scene.notes.join('; '));
  }
  function updateLights() {
    for (const b of $('lights').querySelectorAll('button')) b.classList.toggle('on', b.id === 'light' + st.heldout);
    if (st.light.type === 'point') {
      const q = st.light.position;
      $('sun').textContent = 'point light at (' + q.map((v) => v.toFixed(2)).join(', ') + ') m, intensity ' + st.light.intensity.toPrecision(3);
    } else {
      const d = st.light.direction;
      const el = Math.asin(Math.max(-1, Math.min(1, d[1]))) * 180 / Math.PI;
      const az = Math.atan2(d[0], -d[2]) * 180 / Math.PI;
      $('sun').textContent = 'sun azimuth ' + az.toFixed(1) + '°, elevation ' + el.toFixed(1) + '°';
    }
    drawDome();
    updateInfo();
  }
  function updateInfo() {
    if (!st.model || !st.light) return;
    const m = st.model;
    $('info').textContent = m.label + ': ' + m.bytes + ' bytes on disk (the page loads ' +
      m.loaded_bytes + ' bytes of it: ' + m.files.map((f) => f.name).join(', ') + ', as stored)';
    let fig = 'sun set by hand: no truth to compare with (pick a held-out light)';
    if (st.heldout >= 0) {
      const l = st.scene.lights[st.heldout], h = m.heldout[l.index];
      fig = (l.name || 'light ' + l.index) + ': ';
      if (st.live) fig += 'this page against the truth image (8-bit sRGB at exposure ×' + l.exposure.toPrecision(3) + '): PSNR ' + st.live.toFixed(2) + ' dB; ';
      if (l.type === 'point') fig += 'the report relights point lights with the near-field model, this page with the model\'s own basis (pano-relight --point-model seed)';
      else fig += 'pano-report (CPU, linear, hit pixels): sRGB PSNR ' + (h && h.srgb_psnr != null ? h.srgb_psnr.toFixed(2) + ' dB' : '–') +
        ', PSNR ' + (h && h.psnr != null ? h.psnr.toFixed(2) + ' dB' : '–') +
        ', rel. RMSE ' + (h && h.rel_rmse != null ? h.rel_rmse.toFixed(4) : '–');
    }
    const f = st.scene.fps && st.scene.fps.models ? st.scene.fps.models.find((x) => x.label === m.label) : null;
    if (f) fig += ' · measured ' + f.fps.toFixed(1) + ' fps at ' + f.width + 'x' + f.height + ' (' + st.scene.fps.device + ')';
    if (m.basis === 'traced') {
      const rec = models[m.id];
      fig += ' · sun shadows from a ' + (rec ? rec.sunMapSize : '?') + '² depth map of the occluder proxy, rendered each frame';
      if (st.light.type === 'point') fig += ' (a point light: a ' + (rec ? rec.cubeMapSize : '?') + '² distance cube, 6 renders a frame)';
    }
    $('fig').textContent = fig;
  }
  function drawDome() {
    const dc = $('dome'), x = dc.getContext('2d'), r = dc.width / 2 - 4;
    x.clearRect(0, 0, dc.width, dc.height);
    x.strokeStyle = '#555';
    for (const e of [0, 30, 60]) { x.beginPath(); x.arc(dc.width / 2, dc.height / 2, r * (1 - e / 90), 0, 2 * Math.PI); x.stroke(); }
    if (st.light.type === 'point') return;
    const d = st.light.direction, el = Math.asin(Math.max(-1, Math.min(1, d[1]))), az = Math.atan2(d[0], -d[2]);
    const rr = r * (1 - Math.abs(el) / (Math.PI / 2));
    x.fillStyle = el >= 0 ? '#fd4' : '#a64';
    x.beginPath(); x.arc(dc.width / 2 + rr * Math.sin(az), dc.height / 2 - rr * Math.cos(az), 6, 0, 2 * Math.PI); x.fill();
  }
  function fail(e) { errors.push(String(e && e.message || e)); msg('error: ' + (e && e.message || e)); }

  function panoAngles(px, py) {  // the view direction of panorama pixel (px, py): panorama.hpp
    const phi = 2 * Math.PI * px / W - Math.PI;
    if (st.scene.mapping === 'cylindrical') return [phi, Math.atan((H / 2 - py) * 2 * Math.PI / W)];
    return [phi, Math.PI / 2 - Math.PI * py / H];
  }
  function canvasXY(ev) {
    const r = canvas.getBoundingClientRect();
    return [(ev.clientX - r.left) * canvas.width / r.width, (ev.clientY - r.top) * canvas.height / r.height];
  }
  function pick(ev) {
    const [x, y] = canvasXY(ev);
    if ($('drag').value === 'point' || ev.shiftKey) placePoint(x, y);
    else setSun(...panoAngles(x, y));
  }
  let drag = null;
  canvas.addEventListener('pointerdown', (ev) => {
    drag = { x: ev.clientX, y: ev.clientY, yaw: st.yaw, pitch: st.pitch };
    if (st.view === 'flat') pick(ev);
  });
  canvas.addEventListener('pointermove', (ev) => {
    if (!drag) return;
    if (st.view === 'flat') { pick(ev); return; }
    const r = canvas.getBoundingClientRect(), s = st.fov * Math.PI / 180 / r.height;
    st.yaw = drag.yaw - (ev.clientX - drag.x) * s;
    st.pitch = Math.max(-1.5, Math.min(1.5, drag.pitch + (ev.clientY - drag.y) * s));
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('wheel', (ev) => {
    if (st.view !== 'look') return;
    ev.preventDefault();
    st.fov = Math.max(20, Math.min(120, st.fov * Math.exp(ev.deltaY * 0.001)));
  }, { passive: false });
  const dome = $('dome');
  let domeDrag = false;
  const domeSet = (ev) => {
    const r = dome.getBoundingClientRect(), R = r.width / 2 - 4;
    const dx = ev.clientX - r.left - r.width / 2, dy = ev.clientY - r.top - r.height / 2;
    const rr = Math.min(1, Math.hypot(dx, dy) / R);
    setSun(Math.atan2(dx, -dy), (1 - rr) * Math.PI / 2);
  };
  dome.addEventListener('pointerdown', (ev) => { domeDrag = true; domeSet(ev); });
  dome.addEventListener('pointermove', (ev) => { if (domeDrag) domeSet(ev); });
  dome.addEventListener('pointerup', () => { domeDrag = false; });
  $('model').onchange = () => setModel($('model').value).catch(fail);
  $('scene').onchange = () => { api.loading = loadScene(Number($('scene').value)).catch(fail); };
  $('view').onchange = () => { st.view = $('view').value; };
  $('show').onchange = () => { st.show = $('show').value; };
  $('exposure').oninput = () => setExposure(Math.pow(2, Number($('exposure').value)));
  $('pointPower').oninput = () => {
    if (st.light.type !== 'point') return;
    st.light = { ...st.light, intensity: Math.pow(2, Number($('pointPower').value)) };
    st.heldout = -1;
    updateLights();
  };

  // ---- API and start --------------------------------------------------------------------------------
  Object.assign(api, {
    state: st, render, readPixels, benchmark, setModel, setHeldout, setSun, setExposure,
    set(o) {  // {view, show, exposure, light: {direction, color, intensity}, yaw, pitch, fov}
      if (o.view) { st.view = o.view; $('view').value = o.view; }
      if (o.show) { st.show = o.show; $('show').value = o.show; }
      if (o.exposure !== undefined) setExposure(o.exposure);
      if (o.light) { st.light = lightOf(o.light); st.heldout = o.heldout ?? -1; updateLights(); }
      for (const k of ['yaw', 'pitch', 'fov']) if (o[k] !== undefined) st[k] = o[k];
    },
    pause() { st.running = false; },
  });
  Object.defineProperty(api, 'scene', { get: () => st.scene });
  api.ready = loadScene(st.sceneIndex).then(() => {
    msg('');
    if (params.get('test')) {
      st.running = false;
      const s = document.createElement('script');
      s.src = params.get('test');
      document.body.appendChild(s);
    } else {
      requestAnimationFrame(loop);
    }
  });
  api.ready.catch(fail);
})();
