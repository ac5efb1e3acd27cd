// gv host: the pre-process and its files (see prepare.hpp).
#include "host/prepare.hpp"

#include <png.h>

#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/io.hpp"
#include "host/metric.hpp"
#include "host/parallel.hpp"

#include <nlohmann/json.hpp>
#include <stdlib.h>
#include <sys/stat.h>

namespace gv {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

// The L2 shape distance (x 1e-4 of the first frame's diagonal) of a geometry video's frames to the
// original, on kStretchProbeFrames frames spread over the sequence, kStretchProbeSamples samples
// per direction: the probe both choices of prepare() measure by.
double probe_l2(const MeshAnimation& m, const GeometryVideo& v) {
  const std::vector<Tri> grid = grid_triangles(v.n);
  const double diag = bbox_diagonal(m.positions[0]);
  if (!(diag > 0)) return std::nan("");  // the first frame is a point: no scale to measure by
  const size_t frames = m.frame_count(), probes = std::min<size_t>(frames, kStretchProbeFrames);
  std::vector<double> l2(probes);
  for_chunks(probes, 1, [&](size_t k, size_t, size_t) {
    const size_t f = probes > 1 ? k * (frames - 1) / (probes - 1) : 0;
    l2[k] = surface_distance(TriMesh{m.positions[f], m.faces}, grid_mesh(v.frames[f], grid), kStretchProbeSamples).rms() / diag * 1e4;
  });
  double s = 0;
  for (double x : l2) s += x;
  return s / static_cast<double>(probes);
}

// Parametrizes and resamples on gim.n x gim.n; with `choose_stretch` both stretch maps, keeping
// the nearer by the probe. Sets p.param, p.video, p.outside, p.stretch_all_frames, p.probe_l2*.
void map_and_resample(const MeshAnimation& m, const GimOptions& gim, bool choose_stretch, Prepared& p,
                      const std::function<void(const std::string&)>& stage) {
  auto t0 = std::chrono::steady_clock::now();
  const std::string at = " (" + std::to_string(gim.n) + "x" + std::to_string(gim.n) + ")";
  if (stage) stage("parametrize" + at);
  p.param = parametrize(m, p.cut, gim);
  p.times.parametrize += seconds_since(t0);
  p.stretch_all_frames = gim.stretch.all_frames;
  t0 = std::chrono::steady_clock::now();
  if (stage) stage("rasterize" + at);
  Raster r = rasterize(p.param);
  p.outside = r.outside;
  p.video = resample(m, p.param, r);
  p.times.rasterize += seconds_since(t0);
  p.probe_l2_first = p.probe_l2_all = 0;
  if (!choose_stretch || m.frame_count() < 2) return;
  // The other map, and the L2 shape distance of both on frames spread over the sequence.
  t0 = std::chrono::steady_clock::now();
  GimOptions other = gim;
  other.stretch.all_frames = !gim.stretch.all_frames;
  if (stage) stage(std::string("parametrize: the stretch over ") + (other.stretch.all_frames ? "every frame" : "the first frame") + at);
  Parametrization q = parametrize(m, p.cut, other);
  p.times.parametrize += seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  Raster qr = rasterize(q);
  GeometryVideo qv = resample(m, q, qr);
  if (stage) stage("parametrize: measuring both maps on " + std::to_string(std::min<size_t>(m.frame_count(), kStretchProbeFrames)) + " frames");
  const double mine = probe_l2(m, p.video), theirs = probe_l2(m, qv);
  p.times.rasterize += seconds_since(t0);
  if (!std::isfinite(mine) || !std::isfinite(theirs)) return;  // not measurable: the map as set
  (gim.stretch.all_frames ? p.probe_l2_all : p.probe_l2_first) = mine;
  (gim.stretch.all_frames ? p.probe_l2_first : p.probe_l2_all) = theirs;
  if (theirs < mine) {
    p.param = std::move(q);
    p.video = std::move(qv);
    p.outside = qr.outside;
    p.stretch_all_frames = other.stretch.all_frames;
  }
}

}  // namespace

Prepared prepare(const MeshAnimation& m, const PrepareOptions& opt,
                 const std::function<void(const std::string&)>& stage) {
  Prepared p;
  auto t0 = std::chrono::steady_clock::now();
  p.topo = topology(m.faces, m.vertex_count());
  if (stage) stage("global cut");
  p.cut = global_cut(m, opt.cut, &p.cut_report, [&](int it) {
    if (stage) stage("global cut: path " + std::to_string(it + 1));
  });
  p.times.cut = seconds_since(t0);
  GimOptions gim = opt.gim;
  if (opt.choose_size) gim.n = opt.auto_grid[0];
  map_and_resample(m, gim, opt.choose_stretch, p, stage);
  if (!opt.choose_size) return p;
  // The grid: the larger one where the smaller's resampling error is above the floor and the
  // larger measures nearer (the stretch map kept at the smaller grid is used).
  const int small = opt.auto_grid[0], large = opt.auto_grid[1];
  p.grid_sizes = opt.auto_grid;
  const double measured = p.stretch_all_frames ? p.probe_l2_all : p.probe_l2_first;
  const double kept = measured > 0 ? measured : probe_l2(m, p.video);
  const double big_bytes = static_cast<double>(m.frame_count()) * large * large * kChannels * sizeof(GeometryImage::value_type);
  char why[256];
  if (!std::isfinite(kept)) {
    p.grid_choice = std::to_string(small) + ": the first frame's vertices are all at one point, so the resampling error has no scale";
    return p;
  }
  p.probe_l2_size[0] = kept;
  if (kept <= opt.auto_grid_floor_e4) {
    std::snprintf(why, sizeof why, "%d: its resampling L2 %.3f x 1e-4 is within %.1f", small, kept, opt.auto_grid_floor_e4);
    p.grid_choice = why;
    return p;
  }
  if (big_bytes > opt.auto_grid_max_bytes) {
    std::snprintf(why, sizeof why, "%d (resampling L2 %.3f x 1e-4): %d would hold %.1f GB of samples, over %.0f GiB (--size %d to use it)",
                  small, kept, large, big_bytes / 1e9, opt.auto_grid_max_bytes / (1ull << 30), large);
    p.grid_choice = why;
    return p;
  }
  Prepared big;
  big.cut = p.cut;
  gim.n = large;
  gim.stretch.all_frames = p.stretch_all_frames;
  map_and_resample(m, gim, false, big, stage);
  if (stage) stage("rasterize: measuring " + std::to_string(gim.n) + "x" + std::to_string(gim.n) + " on " +
                   std::to_string(std::min<size_t>(m.frame_count(), kStretchProbeFrames)) + " frames");
  p.probe_l2_size[1] = probe_l2(m, big.video);
  p.times.parametrize += big.times.parametrize;
  p.times.rasterize += big.times.rasterize;
  const bool larger = p.probe_l2_size[1] < kept;
  std::snprintf(why, sizeof why, "%d: resampling L2 %.3f at %d, %.3f at %d (x 1e-4, above %.1f at %d)", larger ? large : small,
                kept, small, p.probe_l2_size[1], large, opt.auto_grid_floor_e4, small);
  p.grid_choice = why;
  if (larger) {
    p.param = std::move(big.param);
    p.video = std::move(big.video);
    p.outside = big.outside;
  }
  return p;
}

void write_gim(const std::string& path, const GeometryImage& img) {
  std::vector<uint8_t> b;
  for (char ch : {'G', 'V', 'G', 'I'}) b.push_back(static_cast<uint8_t>(ch));
  put_u32(b, 1);
  put_u32(b, static_cast<uint32_t>(img.n));
  put_u32(b, 3);
  for (int c = 0; c < 3; ++c)
    for (const float f : img.c[c]) {
      uint32_t u;
      std::memcpy(&u, &f, 4);
      put_u32(b, u);
    }
  write_file_atomic(path, b);
}

GeometryImage read_gim(const std::string& path) {
  const std::vector<uint8_t> b = read_file(path);
  auto u32 = [&](size_t at) {
    return static_cast<uint32_t>(b[at]) | (static_cast<uint32_t>(b[at + 1]) << 8) |
           (static_cast<uint32_t>(b[at + 2]) << 16) | (static_cast<uint32_t>(b[at + 3]) << 24);
  };
  if (b.size() < 16 || std::memcmp(b.data(), "GVGI", 4) != 0) throw std::runtime_error(path + ": not a geometry image (magic GVGI)");
  if (u32(4) != 1) throw std::runtime_error(path + ": geometry image version " + std::to_string(u32(4)) + " unsupported");
  const uint32_t n = u32(8), ch = u32(12);
  if (n < 3 || n > 4097 || ch != 3) throw std::runtime_error(path + ": bad size or channel count");
  if (b.size() != 16 + 12ull * n * n) throw std::runtime_error(path + ": length does not match " + std::to_string(n) + "x" + std::to_string(n));
  GeometryImage img;
  img.n = static_cast<int>(n);
  size_t at = 16;
  for (int c = 0; c < 3; ++c) {
    img.c[c].resize(static_cast<size_t>(n) * n);
    for (float& f : img.c[c]) {
      const uint32_t u = u32(at);
      at += 4;
      std::memcpy(&f, &u, 4);
      if (!std::isfinite(f)) throw std::runtime_error(path + ": non-finite sample");
    }
  }
  return img;
}

void write_png16(const std::string& path, const GeometryImage& img) {
  const std::string tmp = path + ".part";
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot create");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": PNG write failed");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, img.n, img.n, 16, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  double lo[3], hi[3];
  for (int c = 0; c < 3; ++c) {
    lo[c] = *std::min_element(img.c[c].begin(), img.c[c].end());
    hi[c] = *std::max_element(img.c[c].begin(), img.c[c].end());
  }
  std::vector<uint8_t> row(static_cast<size_t>(img.n) * 6);
  for (int r = 0; r < img.n; ++r) {
    for (int x = 0; x < img.n; ++x)
      for (int c = 0; c < 3; ++c) {
        const double v = img.c[c][static_cast<size_t>(r) * img.n + x];
        const double t = hi[c] > lo[c] ? (v - lo[c]) / (hi[c] - lo[c]) : 0.5;
        const unsigned s = static_cast<unsigned>(std::lround(t * 65535));
        row[(x * 3 + c) * 2] = static_cast<uint8_t>(s >> 8);  // PNG is big-endian
        row[(x * 3 + c) * 2 + 1] = static_cast<uint8_t>(s);
      }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": write error");
  fs::rename(tmp, path);
}

namespace {

// A folder that write_prepared made: prepare.json says so.
bool is_gv_prepared(const fs::path& dir) {
  std::ifstream f(dir / "prepare.json");
  if (!f) return false;
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  return !j.is_discarded() && j.is_object() && j.value("format", "") == "gv-prepare";
}

// A new hidden folder beside `final_dir` (mkdtemp: never an existing one).
fs::path make_sibling(const fs::path& final_dir, const char* what) {
  fs::path parent = final_dir.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  fs::create_directories(parent, ec);
  std::string templ = (parent / ("." + final_dir.filename().string() + what + "XXXXXX")).string();
  if (!::mkdtemp(templ.data())) throw std::runtime_error(final_dir.string() + ": cannot create: " + std::strerror(errno));
  const mode_t mask = ::umask(0);  // mkdtemp makes 0700; a prepared folder gets the usual mode
  ::umask(mask);
  fs::permissions(templ, static_cast<fs::perms>(0777 & ~mask), ec);
  return templ;
}

}  // namespace

void check_prepared_output(const std::string& dir, const std::vector<std::string>& inputs, bool overwrite) {
  if (dir.empty() || fs::path(dir).filename().empty() || fs::path(dir).filename() == "." || fs::path(dir).filename() == "..")
    throw std::runtime_error("'" + dir + "': name the prepared folder itself (a new folder, or one gv prepare wrote)");
  for (const std::string& in : inputs)
    if (!in.empty() && path_within(in, dir))
      throw std::runtime_error(dir + ": is or holds the input " + in + "; refusing to replace it");
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) throw std::runtime_error(dir + ": exists and is not a folder; refusing to replace it");
  if (!is_gv_prepared(dir)) throw std::runtime_error(dir + ": exists and is not a gv prepared folder; refusing to replace it");
  if (!overwrite) throw std::runtime_error(dir + ": exists (use --overwrite to replace it)");
}

void write_prepared(const std::string& dir, const MeshAnimation& m, const Prepared& p, const std::vector<std::string>& inputs,
                    bool overwrite) {
  check_prepared_output(dir, inputs, overwrite);
  const fs::path final_dir(dir);
  const fs::path tmp = make_sibling(final_dir, ".part-");
  std::error_code ec;
  if (!fs::create_directories(tmp / "frames", ec) && ec) {
    fs::remove_all(tmp, ec);
    throw std::runtime_error(dir + ": cannot create: " + ec.message());
  }
  try {
    // Stitch table.
    {
      std::ostringstream s;
      s << "# gv stitch table: perimeter positions, clockwise from (0,0); N = " << p.param.n << "\n";
      for (const auto& g : p.param.stitch.groups) {
        s << "group";
        for (uint16_t q : g) s << ' ' << q;
        s << '\n';
      }
      for (const StitchRun& r : p.param.stitch.runs)
        s << "run " << r.a << ' ' << r.b << ' ' << r.length << ' ' << int(r.dir) << '\n';
      const std::string t = s.str();
      write_file_atomic((tmp / "stitch.txt").string(), std::vector<uint8_t>(t.begin(), t.end()));
    }
    // Cut edges, 1-based original vertex indices (split vertices continue the numbering).
    {
      std::ostringstream s;
      s << "# gv cut: edges of the (split) mesh, 1-based vertex indices\n";
      for (const Edge& e : p.param.cut) s << e.first + 1 << ' ' << e.second + 1 << '\n';
      const std::string t = s.str();
      write_file_atomic((tmp / "cut.txt").string(), std::vector<uint8_t>(t.begin(), t.end()));
    }
    // The parametrization as a flat mesh.
    {
      std::ostringstream s;
      s.precision(9);
      s << "# gv parametrization: cut mesh in the plane, x = column, y = row of the " << p.param.n << "^2 grid\n";
      for (const Vec2& q : p.param.uv) s << "v " << q[0] << ' ' << q[1] << " 0\n";
      for (const Tri& t : p.param.cm.faces) s << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
      const std::string t = s.str();
      write_file_atomic((tmp / "param.obj").string(), std::vector<uint8_t>(t.begin(), t.end()));
    }
    // Each original vertex's place in the plane (its first cut copy), for the original-connectivity
    // mode (docs/bitstream.md §17).
    {
      std::ostringstream s;
      s.precision(9);
      s << "# gv original vertices in the plane: column row, one line per original vertex, in order\n";
      for (const Vec2& q : original_uv(p.param)) s << q[0] << ' ' << q[1] << '\n';
      const std::string t = s.str();
      write_file_atomic((tmp / "vertices.txt").string(), std::vector<uint8_t>(t.begin(), t.end()));
    }
    for (size_t f = 0; f < p.video.frames.size(); ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "%04zu.gim", f + 1);
      write_gim((tmp / "frames" / name).string(), p.video.frames[f]);
    }
    write_png16((tmp / "preview.png").string(), p.video.frames[0]);
    {
      nlohmann::json grid_probe = nlohmann::json::object();
      for (int k = 0; k < 2; ++k)
        if (p.grid_sizes[k] > 0)
          grid_probe[std::to_string(p.grid_sizes[k])] = p.probe_l2_size[k] > 0 ? nlohmann::json(p.probe_l2_size[k]) : nlohmann::json(nullptr);
      const nlohmann::json j = {
          {"format", "gv-prepare"}, {"version", 1}, {"source", m.name}, {"grid", p.param.n},
          {"frames", p.video.frames.size()}, {"vertices", m.vertex_count()}, {"faces", m.faces.size()},
          {"genus", p.topo.genus}, {"boundary_loops", p.topo.boundary_loops}, {"cut_edges", p.param.cut.size()},
          {"cut_paths_added", p.cut_report.iterations}, {"stretch_floater", p.param.stretch.floater},
          {"stretch_final", p.param.stretch.final}, {"stretch_frames", p.stretch_all_frames ? "all" : "first"},
          {"grid_probe_l2_e4", grid_probe},
          {"grid_choice", p.grid_choice},
          {"stretch_probe_l2_e4", {{"first", p.probe_l2_first > 0 ? nlohmann::json(p.probe_l2_first) : nlohmann::json(nullptr)},
                                   {"all", p.probe_l2_all > 0 ? nlohmann::json(p.probe_l2_all) : nlohmann::json(nullptr)}}},
          {"corner_splits", p.param.corner_splits},
          {"edge_splits", p.param.edge_splits}, {"stitch_groups", p.param.stitch.groups.size()},
          {"stitch_runs", p.param.stitch.runs.size()},
          {"seconds", {{"load", p.times.load}, {"validate", p.times.validate}, {"cut", p.times.cut},
                       {"parametrize", p.times.parametrize}, {"rasterize", p.times.rasterize}}}};
      // Invalid UTF-8 in a source name is replaced, never written as invalid JSON.
      const std::string t = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
      write_file_atomic((tmp / "prepare.json").string(), std::vector<uint8_t>(t.begin(), t.end()));
    }
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // Swap: the old prepared folder (checked above, and again here) steps aside, the new one moves
  // in, and only then is the old one removed.
  fs::path old;
  if (fs::exists(final_dir, ec)) {
    if (!is_gv_prepared(final_dir)) {
      fs::remove_all(tmp, ec);
      throw std::runtime_error(dir + ": is no longer a gv prepared folder; refusing to replace it");
    }
    old = make_sibling(final_dir, ".old-");
    fs::remove(old, ec);  // rename wants the name free
    fs::rename(final_dir, old, ec);
    if (ec) {
      fs::remove_all(tmp, ec);
      throw std::runtime_error(dir + ": cannot move the old prepared folder aside: " + ec.message());
    }
  }
  fs::rename(tmp, final_dir, ec);
  if (ec) {
    const std::string why = ec.message();
    if (!old.empty()) fs::rename(old, final_dir, ec);
    fs::remove_all(tmp, ec);
    throw std::runtime_error(dir + ": cannot move the prepared folder into place: " + why);
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

bool is_prepared_dir(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::exists(fs::path(path) / "prepare.json", ec);
}

size_t prepared_vertices(const std::string& dir) {
  const std::vector<uint8_t> j = read_file(dir + "/prepare.json");
  const nlohmann::json doc = nlohmann::json::parse(j.begin(), j.end(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("vertices") || !doc["vertices"].is_number_unsigned())
    throw std::runtime_error(dir + "/prepare.json: not valid JSON with a \"vertices\" count");
  return doc["vertices"].get<size_t>();
}

GeometryVideo read_prepared(const std::string& dir) {
  GeometryVideo v;
  v.name = fs::path(dir).filename().string();
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "frames"))
    if (e.path().extension() == ".gim") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error(dir + ": no frames/*.gim");
  for (const std::string& f : files) {
    v.frames.push_back(read_gim(f));
    if (v.frames.back().n != v.frames[0].n) throw std::runtime_error(f + ": grid size differs from the first frame");
  }
  v.n = v.frames[0].n;
  std::ifstream st(fs::path(dir) / "stitch.txt");
  if (!st) throw std::runtime_error(dir + "/stitch.txt: cannot open");
  std::string line;
  int lineno = 0;
  while (std::getline(st, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string kw;
    ss >> kw;
    if (kw == "group") {
      std::vector<uint16_t> g;
      long q;
      while (ss >> q) g.push_back(static_cast<uint16_t>(q));
      v.stitch.groups.push_back(g);
    } else if (kw == "run") {
      long a, b, len, dir_;
      if (!(ss >> a >> b >> len >> dir_)) throw std::runtime_error(dir + "/stitch.txt:" + std::to_string(lineno) + ": run needs a b length dir");
      v.stitch.runs.push_back({static_cast<uint16_t>(a), static_cast<uint16_t>(b), static_cast<uint16_t>(len), static_cast<uint8_t>(dir_)});
    } else {
      throw std::runtime_error(dir + "/stitch.txt:" + std::to_string(lineno) + ": unknown line '" + kw + "'");
    }
  }
  return v;
}

}  // namespace gv
