// panorelight — environment truths in the bake: held-out environment and sky lights
// (env_light.hpp) rendered with the bake's primary pass, BRDF and bounces (bake.hpp, gi.hpp).
//
// Value of pixel p under an environment of radiance E(ω) (the project's units, envmap.hpp):
//   I(p) = (1/π) ∫ E(ω) · brdf_cos(p, n, v, ω) · V(p, ω) dω   (+ the sun disc + bounces)
// with brdf_cos = π·f_r·N·L (shading.hpp) and V the shadow ray's visibility (ω lights p only
// when N·ω > 0 and Ng·ω > 0, as every light of the bake). A white Lambertian surface facing an
// unoccluded constant E has the value E, exactly what pano-relight --env gives it.
//
// Direct light: Monte-Carlo over the hemisphere of the shading normal, cosine-weighted
// (pdf cos/π, so each sample adds E(ω)·brdf_cos/cos), `samples` per pixel rounded up to s²
// with s a multiple of 4, stratified on an s x s grid of (u, v) with one jittered sample per
// cell; the jitter is a counter-based hash (splitmix64) of (seed, pixel, sample), so a pixel's
// value depends only on itself: the same bytes at any thread count. Shadow rays as the bake's
// (from the offset origin, to infinity), 16 samples of one pixel per packet.
// The sky's sun disc is not sampled: it is rendered as the directional light
// PreethamSky::sun_light() (Baker::render: one shadow ray per pixel, no noise, its bounces).
// Bounces (--bounces N > 0): B₀ at every cache point is ρ(x)·(1/π) ∫ E cos V dω, estimated
// the same way with max(16, samples/4) samples (rounded as above) about the cache point's
// normal, then IndirectLight::gather_cache and add_range as for every light (gi.hpp). Rays
// escaping the scene in the final gather see nothing: the sky they would see is direct light,
// counted above.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/bake/bake.hpp"
#include "panorelight/math/env_light.hpp"

namespace pano {

struct EnvRenderStats {
  int samples = 0;        // per pixel, after rounding
  int cache_samples = 0;  // per cache point (0 without bounces)
  uint64_t rays = 0;      // shadow rays traced
  double seconds = 0;
};

// The rounding above: the smallest s² ≥ n with s a multiple of 4.
int stratified_count(int n);

// Renders `env` into rgb (W·H·3 floats: sky + sun + bounces), in parallel over fixed blocks.
EnvRenderStats render_env(const Baker& baker, const EnvLight& env, float* rgb);

// "heldout/env-NNNN.exr": the truth of environment i; "heldout/env-NNNN.sky.exr": the
// radiance of sky i as the equirect image pano-relight --env takes (sky.hpp, sky_equirect).
std::string heldout_env_name(size_t i);
std::string heldout_sky_name(size_t i);
constexpr int kHeldoutSkyWidth = 1024;

// Renders and writes every environment of `envs` (truths as float EXRs with base_meta and the
// entry, skies' radiance images) under out_dir; adds the rays traced to *rays. Returns
// heldout.json's "environments" array: per entry {"index", "light" (env_light_to_json),
// "file" (the truth, bake-relative), "env" (what pano-relight --env takes: the sky image,
// bake-relative, or the environment's file, absolute), "env_intensity" (the scale the relight
// applies to "env": 1 for skies, whose image holds it), "env_hash", "samples",
// "cache_samples", "rays"} (no timings: the same inputs give the same bytes).
nlohmann::ordered_json bake_environments(const Baker& baker, const std::vector<EnvLight>& envs,
                                         const std::string& out_dir,
                                         const nlohmann::ordered_json& base_meta,
                                         const std::string& compression, uint64_t* rays);

}  // namespace pano
