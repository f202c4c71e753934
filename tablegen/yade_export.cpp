// YADE capillary files from direct BridgeFamily solves (yade_export.hpp).
#include "tablegen/yade_export.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "common/input_error.hpp"
#include "tablegen/bridge_family.hpp"

namespace munsat::tablegen {
namespace {

std::string num(double v) { return fmt::format("{}", v); }  // shortest round-trip form

YadeRow to_row(const BridgeProperties& b) {
  // nn_ax = A - mu_Saw.axial (YADE nn33), nn_tr = A - mu_Saw.transverse (YADE nn11).
  return YadeRow{b.gap,        b.ustar,      b.volume,
                 b.force,      b.delta1_deg, b.delta2_deg,
                 b.area - b.mu_Saw.transverse, b.area - b.mu_Saw.axial};
}

// The stable bridge of a family at a gap; the fold itself at (or within round-off above) d_rupt.
std::optional<BridgeProperties> stable_bridge(const BridgeFamily& f, double gap) {
  if (gap >= f.rupture_gap()) {
    if (gap > f.rupture_gap() * (1.0 + 1e-14)) return std::nullopt;
    BridgeProperties b = f.rupture_bridge();
    b.gap = gap;  // the grid value (YADE reads the block's distance from its rows)
    return b;
  }
  return f.stable_at_gap(gap);
}

}  // namespace

void validate(const YadeExportSpec& s) {
  if (!(std::isfinite(s.theta_deg) && s.theta_deg >= 0.0 && s.theta_deg < 90.0))
    throw InputError("--theta", num(s.theta_deg), "allowed 0 <= theta < 90 (degrees)");
  if (s.r_values.empty()) throw InputError("--r", "(empty)", "give at least one radius ratio r >= 1");
  std::set<std::string> names;
  for (double r : s.r_values) {
    if (!(std::isfinite(r) && r >= 1.0)) throw InputError("--r", num(r), "allowed r >= 1 (R2/R1, larger over smaller)");
    if (!names.insert(yade_file_name(r)).second)
      throw InputError("--r", num(r), "each radius ratio once (one file M(r=X) per value)");
  }
  if (!(std::isfinite(s.ustar_min) && s.ustar_min > 0.0))
    throw InputError("--ustar-min", num(s.ustar_min), "allowed ustar-min > 0 (u* = 0 is always the first row)");
  if (!(std::isfinite(s.ustar_max) && s.ustar_max > s.ustar_min))
    throw InputError("--ustar-max", num(s.ustar_max), fmt::format("allowed ustar-max > ustar-min = {}", s.ustar_min));
  if (s.n_ustar < 2) throw InputError("--n-ustar", std::to_string(s.n_ustar), "allowed n-ustar >= 2");
  if (s.n_gap < 2) throw InputError("--n-gap", std::to_string(s.n_gap), "allowed n-gap >= 2");
  if (!(std::isfinite(s.rel_tol) && s.rel_tol >= 1e-14 && s.rel_tol <= 1e-2))
    throw InputError("--rel-tol", num(s.rel_tol), "allowed 1e-14 <= rel-tol <= 1e-2");
  if (s.threads < 0) throw InputError("--threads", std::to_string(s.threads), "allowed threads >= 0 (0: all cores)");
}

std::vector<double> yade_suctions(const YadeExportSpec& s) {
  std::vector<double> u(static_cast<size_t>(s.n_ustar) + 1);
  u[0] = 0.0;
  const double step = std::log(s.ustar_max / s.ustar_min) / (s.n_ustar - 1);
  for (int k = 0; k < s.n_ustar; ++k) u[static_cast<size_t>(k) + 1] = s.ustar_min * std::exp(step * k);
  u.back() = s.ustar_max;  // exact end point
  return u;
}

std::string yade_file_name(double r) { return "M(r=" + num(r) + ")"; }

YadeFile compute_yade_file(double r, const YadeExportSpec& spec, std::ostream* progress) {
  validate(spec);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> u = yade_suctions(spec);
  const long nu = static_cast<long>(u.size());
  const SolverAccuracy acc{spec.rel_tol};

  // Pass 1: one family per u* (the fold; a few tens of solves each).
  std::vector<std::unique_ptr<BridgeFamily>> family(u.size());
  std::vector<std::string> errors(u.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long j = 0; j < nu; ++j) {
    try {
      family[j] = std::make_unique<BridgeFamily>(BridgeParameters{r, spec.theta_deg, u[j]}, acc);
    } catch (const std::exception& e) {
      errors[j] = e.what();
    }
  }
  for (long j = 0; j < nu; ++j)
    if (!errors[j].empty())
      throw std::runtime_error(fmt::format("r = {}, theta = {}, u* = {}: {}", r, spec.theta_deg, u[j], errors[j]));

  YadeFile out;
  out.r = r;
  for (const auto& f : family) out.max_rupture_gap = std::max(out.max_rupture_gap, f->rupture_gap());
  const double dmax = out.max_rupture_gap;
  std::vector<double> gaps(static_cast<size_t>(spec.n_gap));
  for (int k = 0; k < spec.n_gap; ++k) gaps[k] = dmax * k / (spec.n_gap - 1);
  gaps.back() = dmax;

  // Pass 2: the stable bridges of each curve at the grid gaps (one thread per curve).
  std::vector<std::vector<std::optional<YadeRow>>> column(u.size());
  long done = 0;
#pragma omp parallel for schedule(dynamic, 1)
  for (long j = 0; j < nu; ++j) {
    std::vector<std::optional<YadeRow>> col(gaps.size());
    try {
      const BridgeFamily& f = *family[j];
      for (size_t k = 0; k < gaps.size(); ++k) {
        if (gaps[k] > f.rupture_gap() * (1.0 + 1e-14) || gaps[k] < f.min_gap()) continue;
        if (auto b = stable_bridge(f, gaps[k])) {
          YadeRow row = to_row(*b);
          row.gap = gaps[k];
          row.ustar = u[j];
          col[k] = row;
        }
      }
    } catch (const std::exception& e) {
      errors[j] = e.what();
    }
    column[j] = std::move(col);
    family[j].reset();
    if (progress) {
#pragma omp critical(munsat_yade_progress)
      {
        ++done;
        const long step = std::max(1L, nu / 10);
        if (done % step == 0 || done == nu)
          *progress << fmt::format("export-yade: {}: {}/{} suction curves\n", yade_file_name(r), done, nu)
                    << std::flush;
      }
    }
  }
  for (long j = 0; j < nu; ++j)
    if (!errors[j].empty())
      throw std::runtime_error(fmt::format("r = {}, theta = {}, u* = {}: {}", r, spec.theta_deg, u[j], errors[j]));

  // Blocks: the prefix of the u* grid that has a bridge at each gap.
  for (size_t k = 0; k < gaps.size(); ++k) {
    std::vector<YadeRow> block;
    size_t j = 0;
    for (; j < u.size() && column[j][k]; ++j) block.push_back(*column[j][k]);
    for (; j < u.size(); ++j)
      if (column[j][k]) ++out.unrepresentable;
    if (block.empty()) {
      ++out.dropped_blocks;
      continue;
    }
    out.rows += static_cast<long>(block.size());
    out.blocks.push_back(std::move(block));
  }
  if (progress) {
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    *progress << fmt::format(
                     "export-yade: {}: d_max = {:.6g}, {} blocks, {} rows, {} unrepresentable, {} empty blocks "
                     "dropped ({:.1f} s)\n",
                     yade_file_name(r), dmax, out.blocks.size(), out.rows, out.unrepresentable, out.dropped_blocks,
                     sec)
              << std::flush;
  }
  return out;
}

std::string format_yade_file(const YadeFile& file) {
  std::string s = num(file.r) + "\n" + std::to_string(file.blocks.size()) + "\n";
  for (const auto& block : file.blocks) {
    s += std::to_string(block.size()) + "\t0\t0\t0\t0\t0\t0\t0\n";
    for (const YadeRow& w : block)
      s += fmt::format("{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n", w.gap, w.ustar, w.volume, w.force, w.delta1_deg,
                       w.delta2_deg, w.nn11, w.nn33);
  }
  return s;
}

YadeFile parse_yade_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  const std::string name = path.string();
  if (!in) throw FileFormatError(name, "open", "cannot read the file");
  YadeFile f;
  long n_d = 0;
  if (!(in >> f.r)) throw FileFormatError(name, "line 1", "no radius ratio");
  if (!(in >> n_d) || n_d < 1) throw FileFormatError(name, "line 2", "no positive block count");
  for (long b = 0; b < n_d; ++b) {
    long n = 0;
    if (!(in >> n) || n < 1) throw FileFormatError(name, fmt::format("block {}", b), "no positive row count");
    std::string rest;
    std::getline(in, rest);  // YADE skips the rest of the header line
    std::vector<YadeRow> block(static_cast<size_t>(n));
    for (auto& w : block) {
      if (!(in >> w.gap >> w.ustar >> w.volume >> w.force >> w.delta1_deg >> w.delta2_deg >> w.nn11 >> w.nn33))
        throw FileFormatError(name, fmt::format("block {}", b), "truncated row");
    }
    f.rows += n;
    f.blocks.push_back(std::move(block));
  }
  std::string extra;
  if (in >> extra) throw FileFormatError(name, "end", "data after the last block");
  f.max_rupture_gap = f.blocks.back().back().gap;
  return f;
}

YadeExportReport export_yade(const YadeExportSpec& spec, const std::filesystem::path& out_dir,
                             std::ostream* progress) {
  validate(spec);
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir) || ::access(out_dir.c_str(), W_OK | X_OK) != 0)
    throw InputError("--out-dir", out_dir.string(), "a writable directory (created if missing)");
  if (spec.threads > 0) omp_set_num_threads(spec.threads);
  if (progress) {
    std::set<double> yade(kYadeRadiusRatios.begin(), kYadeRadiusRatios.end()), mine(spec.r_values.begin(), spec.r_values.end());
    if (yade != mine)
      *progress << "export-yade: note: YADE's Law2_ScGeom_CapillaryPhys_Capillarity reads exactly the ten files "
                   "M(r=1), M(r=1.1), M(r=1.25), M(r=1.5), M(r=1.75), M(r=2), M(r=3), M(r=4), M(r=5), M(r=10)\n";
  }
  YadeExportReport report;
  for (double r : spec.r_values) {
    const YadeFile file = compute_yade_file(r, spec, progress);
    const fs::path final_path = out_dir / yade_file_name(r);
    const fs::path tmp = out_dir / fmt::format(".{}.tmp.{}", yade_file_name(r), ::getpid());
    {
      std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
      if (!o) throw InputError("--out-dir", out_dir.string(), "a writable directory (cannot create " + tmp.string() + ")");
      o << format_yade_file(file);
      o.flush();
      if (!o) {
        fs::remove(tmp, ec);
        throw std::runtime_error("writing " + tmp.string() + " failed");
      }
    }
    fs::rename(tmp, final_path, ec);
    if (ec) {
      fs::remove(tmp, ec);
      throw std::runtime_error("renaming to " + final_path.string() + " failed");
    }
    report.files.push_back(final_path);
    report.rows += file.rows;
    report.unrepresentable += file.unrepresentable;
  }
  return report;
}

}  // namespace munsat::tablegen
