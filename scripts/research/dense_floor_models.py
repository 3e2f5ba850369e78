#!/usr/bin/env python3
# What a dense grid's floor asks of a model (issue 14's "within 1.5 dB of the floor"): reads a
# bake WITH reference panoramas (pano-bake --grid latlong:NTxNP, no --no-ref; 256x64 keeps it
# to 1.6 GB of float responses for 64x128) and, optionally, a cpca fit of it (pano-fit BAKE
# --basis cpca), and prints the mean sRGB PSNR over the hit pixels of the first 7 held-out
# lights (the attic's suns) for: the floor, the floor with one colour per pixel (cpca's
# square-root-weighted rule) or two, per-pixel Haar approximations of the response, and, with
# a fit, the fit itself, per-term RGB coefficients, and the fit plus a sparse Haar residual.
# Needs python3-numpy and python3-openimageio (Debian). Measured 2026-12-22: README.md,
# "Within 1.5 dB of the 64x128 floor".
#   usage: dense_floor_models.py BAKE LIGHTS.json [FIT]
import json, os, sys, glob
import numpy as np
import OpenImageIO as oiio

bake, lights_file = sys.argv[1], sys.argv[2]
fit = sys.argv[3] if len(sys.argv) > 3 else None
man = json.load(open(os.path.join(bake, "manifest.json")))
nt, nph = [int(v) for v in man["grid"]["spec"].split(":")[1].split("x")]
wq = np.array(man["grid"]["weights"], np.float32)
dirs = np.array(man["grid"]["directions"])


def read(p):
    b = oiio.ImageBuf(p)
    return b.get_pixels(oiio.FLOAT), b.spec().channelnames


refs = sorted(glob.glob(os.path.join(bake, "ref", "*.exr")))
N = len(refs)
assert N == nt * nph, "a lat-long bake with its reference panoramas"
H, W = read(refs[0])[0].shape[:2]
P = H * W
S = np.empty((P, N, 3), np.float32)  # the grid samples, pixel-major
for l, f in enumerate(refs):
    S[:, l, :] = read(f)[0][..., :3].reshape(P, 3)
L = json.load(open(lights_file))["lights"][:7]
truth = [read(os.path.join(bake, "heldout", f"{i:04d}.exr"))[0][..., :3].reshape(P, 3) for i in range(7)]
hit = np.abs(S).sum(axis=(1, 2)) > 0


def enc(v):  # sRGB encoding of values clamped to [0, 1] (metrics.cpp)
    v = np.clip(v, 0, 1)
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.power(v, 1 / 2.4) - 0.055)


def taps(d):  # bilinear in (phi, theta) on the ring grid (grid_interp.hpp)
    d = np.asarray(d, float) / np.linalg.norm(d)
    tj = np.arccos(np.clip(d[2], -1, 1)) / np.pi * nt - 0.5
    ti = (np.arctan2(d[1], d[0]) % (2 * np.pi)) / (2 * np.pi) * nph - 0.5
    j0, i0 = int(np.floor(tj)), int(np.floor(ti))
    fj, fi = tj - j0, ti - i0
    return [(min(max(j0 + dj, 0), nt - 1) * nph + (i0 + di) % nph, wj * wi)
            for dj, wj in ((0, 1 - fj), (1, fj)) for di, wi in ((0, 1 - fi), (1, fi))]


def score(label, relit):  # relit(d) -> [P, 3] for unit intensity and colour
    r = []
    for i, Ld in enumerate(L):
        v = relit(Ld["direction"]) * (Ld["intensity"] * np.array(Ld["color"]))
        e = enc(v[hit]) - enc(truth[i][hit])
        r.append(-10 * np.log10(np.mean(e * e)))
    print(f"{label}: {np.mean(r):.2f} dB", np.round(r, 2), flush=True)


def scalar(a, s):  # relight a(p) * s(p, L)
    return lambda d: a * sum(w * s[:, l:l + 1] for l, w in taps(d))


score("floor", lambda d: sum(w * S[:, l, :] for l, w in taps(d)))
# cpca's colour rule: top eigenvector of sum_l w_l |T_l|^(1/2) T^_l T^_l^T (cpca.hpp step 1).
nrm = np.linalg.norm(S, axis=2)
wt = np.where(nrm > 1e-6, np.sin(np.arccos(np.clip(dirs[:, 2], -1, 1)))[None, :] *
              np.maximum(nrm, 1e-6) ** -1.5, 0)
G = np.einsum("pn,pnc,pnd->pcd", wt, S.astype(np.float64), S.astype(np.float64)) + 1e-12 * np.eye(3)
V = np.linalg.eigh(G)[1]
a, a2 = V[:, :, 2], V[:, :, 1]
a *= np.sign(a.sum(axis=1, keepdims=True) + 1e-30)
s = np.einsum("pnc,pc->pn", S, a).astype(np.float32)
s2 = np.einsum("pnc,pc->pn", S, a2).astype(np.float32)
score("floor, one colour per pixel", scalar(a, s))
score("floor, two colours per pixel", lambda d: scalar(a, s)(d) + scalar(a2, s2)(d))


def haar(x):  # orthonormal nonstandard 2D Haar of [P, n, n]
    x, n = x.copy(), x.shape[1]
    while n > 1:
        b, h = x[:, :n, :n], n // 2
        p, q, r, t = b[:, 0::2, 0::2], b[:, 0::2, 1::2], b[:, 1::2, 0::2], b[:, 1::2, 1::2]
        out = [(p + q + r + t) / 2, (p - q + r - t) / 2, (p + q - r - t) / 2, (p - q - r + t) / 2]
        x[:, :h, :h], x[:, :h, h:n], x[:, h:n, :h], x[:, h:n, h:n] = out
        n = h
    return x


def ihaar(x):
    x, n = x.copy(), 1
    while n < x.shape[1]:
        ll, lh = x[:, :n, :n].copy(), x[:, :n, n:2 * n].copy()
        hl, hh = x[:, n:2 * n, :n].copy(), x[:, n:2 * n, n:2 * n].copy()
        b = np.empty((x.shape[0], 2 * n, 2 * n), x.dtype)
        b[:, 0::2, 0::2], b[:, 0::2, 1::2] = (ll + lh + hl + hh) / 2, (ll - lh + hl - hh) / 2
        b[:, 1::2, 0::2], b[:, 1::2, 1::2] = (ll + lh - hl - hh) / 2, (ll - lh - hl + hh) / 2
        x[:, :2 * n, :2 * n] = b
        n *= 2
    return x


def top_k_haar(f, K):  # f [P, N] on the nt x nph image as nph/nt squares: keep K per pixel
    img = f.reshape(P, nt, nph)
    sq = nph // nt
    C = np.concatenate([haar(img[:, :, k * nt:(k + 1) * nt]).reshape(P, -1) for k in range(sq)], 1)
    idx = np.argpartition(-np.abs(C), K, axis=1)[:, :K]
    Ck = np.zeros_like(C)
    np.put_along_axis(Ck, idx, np.take_along_axis(C, idx, 1), 1)
    return np.concatenate([ihaar(Ck[:, k * nt * nt:(k + 1) * nt * nt].reshape(P, nt, nt))
                           for k in range(sq)], axis=2).reshape(P, N)


for K in (8, 16, 32, 64):
    score(f"per-pixel Haar, {K} coefficients", scalar(a, top_k_haar(s, K)))
if fit:
    fj = json.load(open(os.path.join(fit, "fit.json")))
    C, t = fj["clusters"], fj["terms"]
    cp, names = read(os.path.join(fit, "cpca.exr"))
    cp = cp.reshape(P, -1)
    ci = {n: i for i, n in enumerate(names)}
    cl = cp[:, ci["cluster"]].astype(int)
    af = cp[:, [ci["a.R"], ci["a.G"], ci["a.B"]]]
    w = cp[:, [ci[f"w{j:02d}"] for j in range(t)]]
    Bp = read(os.path.join(fit, "bases.exr"))[0].reshape(C, t + 1, N)[cl][:, :t, :]
    model = np.einsum("pj,pjn->pn", w, Bp)
    score(f"cpca {C}x{t}", scalar(af, model))
    c = np.einsum("pnc,pjn,n->pjc", S, Bp, wq)  # per-term RGB least squares
    score("per-term RGB coefficients", lambda d: sum(x * np.einsum("pj,pjc->pc", Bp[:, :, l], c)
                                                     for l, x in taps(d)))
    sf = np.einsum("pnc,pc->pn", S, af)
    for K in (4, 8, 16, 32):
        score(f"cpca + Haar residual, {K} coefficients", scalar(af, model + top_k_haar(sf - model, K)))
