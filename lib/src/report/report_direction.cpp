// The report's error per grid light direction, and its small helpers (report_data.hpp).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/fit/shfit.hpp"
#include "panorelight/report/report_data.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace fs = std::filesystem;

namespace pano {

DirectionErrors direction_errors(const std::string& tiles_dir, const FitInfo& fit) {
  TileStoreReader reader(tiles_dir);
  const LightGrid& grid = reader.bake().grid;
  const FitOptions opt = sh_fit_options(fit);
  const ShProjection P = make_projection(grid, opt);

  DirectionErrors d;
  d.grid = grid.spec();
  d.k = opt.k;
  d.method = fit_method_name(opt);
  d.dirs = grid.dirs;
  const size_t N = grid.size();
  const int k = opt.k;
  std::vector<double> st(N, 0.0), sr(N, 0.0), sl(N, 0.0);
  std::vector<float> tile, coeffs(size_t(k) * 3);
  FitScratch scratch;
  const TileLayout& lay = reader.layout();
  // Sampled pixels: every 3rd tile, every 5th pixel of it (fixed, so deterministic).
  for (size_t t = 0; t < lay.tile_count(); t += 3) {
    reader.read_tile(t, tile);
    const size_t np = lay.tile_pixels(t);
    for (size_t p = 0; p < np; p += 5) {
      const float* T = &tile[p * N * 3];
      project_pixels(P, T, 1, coeffs.data(), scratch);
      for (size_t j = 0; j < N; ++j) {
        const double* Y = &P.Y[j * size_t(k)];
        const double loo =
            P.loo_defined && P.hat_diag[j] < 1 - 1e-9 ? 1.0 / (1.0 - P.hat_diag[j]) : kNaN;
        for (int c = 0; c < 3; ++c) {
          double f = 0;
          for (int i = 0; i < k; ++i) f += Y[i] * coeffs[size_t(i) * 3 + c];
          const double r = T[j * 3 + c] - f;
          st[j] += double(T[j * 3 + c]) * T[j * 3 + c];
          sr[j] += r * r;
          sl[j] += r * r * loo * loo;
        }
      }
      ++d.pixels;
    }
  }
  const double n = double(d.pixels) * 3;
  for (size_t j = 0; j < N; ++j) {
    d.rms_tile.push_back(n > 0 ? std::sqrt(st[j] / n) : kNaN);
    d.rms_residual.push_back(n > 0 ? std::sqrt(sr[j] / n) : kNaN);
    d.rms_loo.push_back(n > 0 ? std::sqrt(sl[j] / n) : kNaN);
  }
  return d;
}

void gnuplot_svg(const std::string& gnuplot, const std::string& charts_dir, const std::string& name,
                 const std::string& script, int w, int h) {
  make_dirs(charts_dir);
  const std::string svg = (fs::path(charts_dir) / (name + ".svg")).string();
  const std::string gp = (fs::path(charts_dir) / (name + ".gp")).string();
  AtomicFile out(svg);
  std::string full = fmt::format(
      "set terminal svg size {},{} font 'sans,11' background '#ffffff'\n"
      "set output '{}'\nset encoding utf8\nset grid\nset key outside right top\n{}\n"
      "unset output\n",
      w, h, out.tmp_path(), script);
  std::string keep = fmt::format(
      "# regenerate: gnuplot {}.gp (writes {}.svg)\nset terminal svg size {},{} font 'sans,11' "
      "background '#ffffff'\nset output '{}.svg'\nset encoding utf8\nset grid\nset key outside "
      "right top\n{}\n",
      name, name, w, h, name, script);
  write_file_atomic(gp, keep);
  // gnuplot's warnings (e.g. "empty y range" for a single point) go to a log, shown on failure;
  // an AtomicFile temporary (never committed), so a signal removes it too.
  AtomicFile log_tmp(svg + ".log");
  const std::string& log = log_tmp.tmp_path();
  FILE* pipe = popen((gnuplot + " 2>'" + log + "'").c_str(), "w");
  if (!pipe) throw_io(svg, "cannot run {}", gnuplot);
  fwrite(full.data(), 1, full.size(), pipe);
  const int rc = pclose(pipe);
  std::string msg;
  if (fs::exists(log)) {
    msg = read_file(log);
    fs::remove(log);
  }
  if (rc != 0 || !fs::exists(out.tmp_path()) || fs::file_size(out.tmp_path()) == 0)
    throw_io(svg, "{} failed (status {}) on {}: {}", gnuplot, rc, gp, msg);
  out.commit();
}

std::string fmt_num(double v, int prec) {
  if (std::isnan(v)) return "–";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  return fmt::format("{:.{}f}", v, prec);
}

nlohmann::ordered_json num_or_null(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

}  // namespace pano
