// gv host: mesh input and validation.
#include "host/mesh.hpp"

#include "host/parallel.hpp"

#include "host/gltf.hpp"

#include <glob.h>

#include <algorithm>
#include <exception>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace gv {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      std::string x = a.substr(i, i2 - i), y = b.substr(j, j2 - j);
      x.erase(0, std::min(x.find_first_not_of('0'), x.size() - 1));
      y.erase(0, std::min(y.find_first_not_of('0'), y.size() - 1));
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

MeshFrame read_obj(const std::string& path) {
  std::string text;
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(path, std::string("cannot open: ") + std::strerror(errno));
    std::ostringstream all;
    all << f.rdbuf();
    text = std::move(all).str();  // NUL-terminated, so strtod and strtol stop at its end
  }
  MeshFrame m;
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  size_t lineno = 0;
  const char* p = text.c_str();
  const char* const stop = p + text.size();
  std::vector<int> poly;
  while (p < stop) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(stop - p)));
    if (!eol) eol = stop;
    ++lineno;
    const char* q = p;
    const char kind = eol - p >= 2 && (p[1] == ' ' || p[1] == '\t') ? p[0] : 0;
    p = eol + 1;
    if (kind != 'v' && kind != 'f') continue;
    auto where = [&] { return path + ":" + std::to_string(lineno); };
    // The line's next whitespace-separated token, as [b, e); false at its end.
    q += 2;
    auto token = [&](const char*& b, const char*& e) {
      while (q < eol && space(*q)) ++q;
      b = q;
      while (q < eol && !space(*q)) ++q;
      e = q;
      return b != e;
    };
    const char *b, *e;
    if (kind == 'v') {
      Vec3 v;
      for (int k = 0; k < 3; ++k) {
        if (!token(b, e)) fail(where(), "vertex needs three coordinates");
        char* end = nullptr;
        v[k] = std::strtod(b, &end);
        if (end != e) fail(where(), "vertex coordinate '" + std::string(b, e) + "' is not a number");
      }
      m.vertices.push_back(v);
      continue;
    }
    poly.clear();
    while (token(b, e)) {
      const char* slash = static_cast<const char*>(std::memchr(b, '/', static_cast<size_t>(e - b)));
      const char* idx_end = slash ? slash : e;
      char* end = nullptr;
      const long v = idx_end == b ? 0 : std::strtol(b, &end, 10);
      if (idx_end == b || end != idx_end || v == 0) fail(where(), "face index '" + std::string(b, e) + "' is not a vertex number");
      const long n = static_cast<long>(m.vertices.size());
      const long z = v > 0 ? v - 1 : n + v;  // negative: relative to the end
      if (z < 0 || z >= n) fail(where(), "face index " + std::to_string(v) + " refers to no vertex (" + std::to_string(n) + " so far)");
      poly.push_back(static_cast<int>(z));
    }
    if (poly.size() < 3) fail(where(), "face has fewer than three corners");
    if (poly.size() > 3) ++m.polygons_split;
    for (size_t k = 1; k + 1 < poly.size(); ++k) m.faces.push_back({poly[0], poly[k], poly[k + 1]});
  }
  if (m.vertices.empty()) fail(path, "no vertices");
  if (m.faces.empty()) fail(path, "no faces");
  return m;
}

namespace {

struct PlyProperty {
  std::string name, type, count_type;  // count_type set for lists
  bool list = false;
};
struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> props;
};

size_t ply_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double ply_binary(const unsigned char* p, const std::string& t) {
  auto get = [&](auto v) { std::memcpy(&v, p, sizeof v); return static_cast<double>(v); };
  if (t == "char" || t == "int8") return get(int8_t{});
  if (t == "uchar" || t == "uint8") return get(uint8_t{});
  if (t == "short" || t == "int16") return get(int16_t{});
  if (t == "ushort" || t == "uint16") return get(uint16_t{});
  if (t == "int" || t == "int32") return get(int32_t{});
  if (t == "uint" || t == "uint32") return get(uint32_t{});
  if (t == "float" || t == "float32") return get(float{});
  return get(double{});
}

}  // namespace

MeshFrame read_ply(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::string line;
  std::getline(f, line);
  if (line.rfind("ply", 0) != 0) fail(path, "not a PLY file (no 'ply' magic)");
  std::string format;
  std::vector<PlyElement> elems;
  while (std::getline(f, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string kw;
    ss >> kw;
    if (kw == "format") ss >> format;
    else if (kw == "element") {
      PlyElement e;
      ss >> e.name >> e.count;
      elems.push_back(e);
    } else if (kw == "property") {
      if (elems.empty()) fail(path, "property before any element");
      PlyProperty p;
      std::string t;
      ss >> t;
      if (t == "list") {
        p.list = true;
        ss >> p.count_type >> p.type >> p.name;
      } else {
        p.type = t;
        ss >> p.name;
      }
      if (!ply_size(p.type) || (p.list && !ply_size(p.count_type))) fail(path, "unknown PLY type in '" + line + "'");
      elems.back().props.push_back(p);
    } else if (kw == "end_header") {
      break;
    }
  }
  if (format != "ascii" && format != "binary_little_endian")
    fail(path, "PLY format '" + format + "' not supported (ascii, binary_little_endian)");
  MeshFrame m;
  const bool ascii = format == "ascii";
  std::error_code size_ec;
  const uintmax_t file_bytes = fs::file_size(path, size_ec);
  std::vector<unsigned char> buf;
  for (const PlyElement& e : elems) {
    int ix = -1, iy = -1, iz = -1, iface = -1;
    for (size_t k = 0; k < e.props.size(); ++k) {
      if (e.props[k].name == "x") ix = static_cast<int>(k);
      if (e.props[k].name == "y") iy = static_cast<int>(k);
      if (e.props[k].name == "z") iz = static_cast<int>(k);
      if (e.props[k].list && (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index")) iface = static_cast<int>(k);
    }
    if (e.name == "vertex" && (ix < 0 || iy < 0 || iz < 0)) fail(path, "vertex element lacks x, y or z");
    // Every row takes at least a byte of the file: a larger count is a lie, not a reason to loop.
    if (e.count > 0 && (e.props.empty() || e.count > file_bytes))
      fail(path, "element " + e.name + " claims " + std::to_string(e.count) + " rows, more than the file holds");
    for (size_t r = 0; r < e.count; ++r) {
      Vec3 v{};
      std::vector<int> poly;
      for (size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& p = e.props[k];
        auto scalar = [&](const std::string& t) {
          double x;
          if (ascii) {
            if (!(f >> x)) fail(path, e.name + " " + std::to_string(r) + ": truncated");
          } else {
            buf.resize(ply_size(t));
            if (!f.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size())))
              fail(path, e.name + " " + std::to_string(r) + ": truncated");
            x = ply_binary(buf.data(), t);
          }
          return x;
        };
        if (p.list) {
          const double cnt = scalar(p.count_type);
          if (!(cnt >= 0 && cnt <= 1000)) fail(path, e.name + " " + std::to_string(r) + ": bad list length");
          for (int q = 0; q < static_cast<int>(cnt); ++q) {
            const double idx = scalar(p.type);
            if (static_cast<int>(k) != iface) continue;
            if (!(idx >= 0 && idx < static_cast<double>(m.vertices.size())))
              fail(path, "face " + std::to_string(r) + " refers to vertex " + std::to_string(idx) + ", which does not exist");
            poly.push_back(static_cast<int>(idx));
          }
        } else {
          const double x = scalar(p.type);
          if (static_cast<int>(k) == ix) v[0] = x;
          if (static_cast<int>(k) == iy) v[1] = x;
          if (static_cast<int>(k) == iz) v[2] = x;
        }
      }
      if (e.name == "vertex") m.vertices.push_back(v);
      if (e.name == "face") {
        if (poly.size() < 3) fail(path, "face " + std::to_string(r) + " has fewer than three corners");
        for (int idx : poly)
          if (idx < 0 || static_cast<size_t>(idx) >= m.vertices.size())
            fail(path, "face " + std::to_string(r) + " refers to vertex " + std::to_string(idx) + ", which does not exist");
        if (poly.size() > 3) ++m.polygons_split;
        for (size_t k = 1; k + 1 < poly.size(); ++k) m.faces.push_back({poly[0], poly[k], poly[k + 1]});
      }
    }
  }
  if (m.vertices.empty()) fail(path, "no vertices");
  if (m.faces.empty()) fail(path, "no faces");
  return m;
}

MeshFrame read_mesh(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") return read_obj(path);
  if (ext == ".ply") return read_ply(path);
  fail(path, "unknown mesh format '" + ext + "' (.obj, .ply; glTF via .gltf/.glb)");
}

std::vector<std::string> frame_files(const std::string& input) {
  std::vector<std::string> out;
  if (input.find_first_of("*?[") != std::string::npos && input.find(',') == std::string::npos) {
    // A glob (quoted, so the shell left it alone): its matches in natural order.
    glob_t g{};
    const int rc = ::glob(input.c_str(), 0, nullptr, &g);
    if (rc == 0)
      for (size_t i = 0; i < g.gl_pathc; ++i) out.push_back(g.gl_pathv[i]);
    globfree(&g);
    if (out.empty()) fail(input, "the pattern matches no file");
    std::sort(out.begin(), out.end(), [](const std::string& a, const std::string& b) {
      return natural_less(fs::path(a).filename().string(), fs::path(b).filename().string());
    });
    return out;
  }
  if (input.find(',') != std::string::npos) {
    std::stringstream ss(input);
    std::string part;
    while (std::getline(ss, part, ','))
      if (!part.empty()) out.push_back(part);
    return out;
  }
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    for (const auto& e : fs::directory_iterator(input)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (e.is_regular_file() && (ext == ".obj" || ext == ".ply")) out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end(), [](const std::string& a, const std::string& b) {
      return natural_less(fs::path(a).filename().string(), fs::path(b).filename().string());
    });
    if (out.empty()) fail(input, "folder holds no .obj or .ply frames");
    return out;
  }
  if (!fs::exists(input, ec)) fail(input, "no such file or folder");
  out.push_back(input);
  return out;
}

MeshAnimation load_frames(const std::vector<std::string>& files, const std::string& name) {
  MeshAnimation a;
  a.name = name;
  std::vector<Tri> faces0;
  // The files are read kBlock at a time at once on the pool and checked in order, so the error
  // reported is the first file's in order, as reading them one by one, and at most kBlock frames'
  // faces are held besides the first's.
  constexpr size_t kBlock = 16;
  std::vector<MeshFrame> read(kBlock);
  std::vector<std::exception_ptr> failed(kBlock);
  for (size_t k = 0; k < files.size(); ++k) {
    if (k % kBlock == 0)
      for_chunks(std::min(kBlock, files.size() - k), 1, [&](size_t j, size_t, size_t) {
        failed[j] = nullptr;
        try {
          read[j] = read_mesh(files[k + j]);
        } catch (...) {
          failed[j] = std::current_exception();
        }
      });
    if (failed[k % kBlock]) std::rethrow_exception(failed[k % kBlock]);
    MeshFrame f = std::move(read[k % kBlock]);
    if (k == 0) {
      faces0 = f.faces;
      if (f.polygons_split)
        a.notes.push_back(files[k] + ": " + std::to_string(f.polygons_split) + " polygons triangulated");
    } else {
      if (f.vertices.size() != a.positions[0].size())
        fail(files[k], "has " + std::to_string(f.vertices.size()) + " vertices, frame 1 (" + files[0] + ") has " +
                           std::to_string(a.positions[0].size()) + ": connectivity differs");
      if (f.faces.size() != faces0.size())
        fail(files[k], "has " + std::to_string(f.faces.size()) + " faces, frame 1 has " + std::to_string(faces0.size()) +
                           ": connectivity differs");
      for (size_t i = 0; i < faces0.size(); ++i)
        if (f.faces[i] != faces0[i])
          fail(files[k], "face " + std::to_string(i + 1) + " differs from frame 1: connectivity differs");
    }
    for (size_t v = 0; v < f.vertices.size(); ++v)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(f.vertices[v][c]))
          fail(files[k], "vertex " + std::to_string(v + 1) + " has a non-finite coordinate");
    a.positions.push_back(std::move(f.vertices));
    a.frame_files.push_back(files[k]);
  }
  a.faces = std::move(faces0);
  drop_unused_vertices(a);
  return a;
}

void drop_unused_vertices(MeshAnimation& a) {
  const size_t nv = a.positions.empty() ? 0 : a.positions[0].size();
  std::vector<int> remap(nv, -1);
  for (const Tri& t : a.faces)
    for (int v : t) remap[v] = 0;
  int next = 0;
  for (size_t v = 0; v < nv; ++v)
    if (remap[v] == 0) remap[v] = next++;
  if (static_cast<size_t>(next) == nv) return;
  a.notes.push_back(std::to_string(nv - next) + " unused vertices dropped");
  for (auto& frame : a.positions) {
    std::vector<Vec3> kept(next);
    for (size_t v = 0; v < nv; ++v)
      if (remap[v] >= 0) kept[remap[v]] = frame[v];
    frame.swap(kept);
  }
  for (Tri& t : a.faces)
    for (int& v : t) v = remap[v];
}

size_t drop_folds(std::vector<Tri>& faces) {
  std::map<std::array<int, 3>, std::vector<size_t>> by_set;
  for (size_t i = 0; i < faces.size(); ++i) {
    std::array<int, 3> k = faces[i];
    std::sort(k.begin(), k.end());
    by_set[k].push_back(i);
  }
  std::vector<char> drop(faces.size(), 0);
  for (const auto& [k, list] : by_set) {
    if (k[0] == k[1] || k[1] == k[2]) {
      for (size_t i : list) drop[i] = 1;  // a repeated vertex
      continue;
    }
    // Coincident pairs of opposite orientation are a fold; drop them two by two.
    std::vector<size_t> even, odd;
    for (size_t i : list) {
      const Tri& t = faces[i];
      const int lo = static_cast<int>(std::min_element(t.begin(), t.end()) - t.begin());
      (t[(lo + 1) % 3] == k[1] ? even : odd).push_back(i);
    }
    for (size_t j = 0; j < std::min(even.size(), odd.size()); ++j) drop[even[j]] = drop[odd[j]] = 1;
  }
  std::vector<Tri> kept;
  for (size_t i = 0; i < faces.size(); ++i)
    if (!drop[i]) kept.push_back(faces[i]);
  const size_t dropped = faces.size() - kept.size();
  faces.swap(kept);
  return dropped;
}

MeshAnimation load_animation(const std::string& input) {
  std::string ext = fs::path(input).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (input.find(',') == std::string::npos && (ext == ".gltf" || ext == ".glb")) {
    std::error_code ec;
    if (!fs::exists(input, ec)) fail(input, "no such file");
    return load_gltf(input);
  }
  const std::vector<std::string> files = frame_files(input);
  return load_frames(files, fs::path(input).filename().string());
}

void validate(const MeshAnimation& m) {
  const std::string& first = m.frame_files.empty() ? m.name : m.frame_files[0];
  const size_t nv = m.vertex_count();
  // Coordinates: the geometry images hold float32 (GeometryImage, the .gim format).
  for (size_t f = 0; f < m.positions.size(); ++f)
    for (size_t v = 0; v < m.positions[f].size(); ++v)
      for (int c = 0; c < 3; ++c)
        if (!(std::fabs(m.positions[f][v][c]) <= std::numeric_limits<float>::max()))
          fail(f < m.frame_files.size() ? m.frame_files[f] : m.name,
               "vertex " + std::to_string(v + 1) + " has a coordinate beyond float32 range (" +
                   std::to_string(m.positions[f][v][c]).substr(0, 24) + ")");
  // Degenerate faces: repeated corners, or zero area in every frame.
  for (size_t i = 0; i < m.faces.size(); ++i) {
    const Tri& t = m.faces[i];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      fail(first, "face " + std::to_string(i + 1) + " is degenerate (repeats a vertex)");
    bool any_area = false;
    for (const auto& p : m.positions) {
      const Vec3 &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
      const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const Vec3 x{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      if (x[0] * x[0] + x[1] * x[1] + x[2] * x[2] > 0) { any_area = true; break; }
    }
    if (!any_area) fail(first, "face " + std::to_string(i + 1) + " is degenerate (zero area in every frame)");
  }
  // Edges: each used by one or two faces, with opposite orientations when two.
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (size_t i = 0; i < m.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int a = m.faces[i][k], b = m.faces[i][(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(i));
    }
  for (const auto& kv : edges) {
    const std::pair<int, int>& e = kv.first;  // (not a structured binding: clang 14 cannot capture those)
    const std::vector<int>& fs_ = kv.second;
    if (fs_.size() > 2)
      fail(first, "edge " + std::to_string(e.first + 1) + "-" + std::to_string(e.second + 1) + " is non-manifold (" +
                      std::to_string(fs_.size()) + " faces)");
    if (fs_.size() == 2) {
      auto dir = [&](int f) {
        for (int k = 0; k < 3; ++k)
          if (m.faces[f][k] == e.first && m.faces[f][(k + 1) % 3] == e.second) return 1;
        return -1;
      };
      if (dir(fs_[0]) == dir(fs_[1]))
        fail(first, "faces " + std::to_string(fs_[0] + 1) + " and " + std::to_string(fs_[1] + 1) +
                        " have inconsistent orientation across edge " + std::to_string(e.first + 1) + "-" +
                        std::to_string(e.second + 1));
    }
  }
  // Vertices: the faces around each must form one fan (one edge-connected wedge).
  std::vector<std::vector<int>> vf(nv);
  for (size_t i = 0; i < m.faces.size(); ++i)
    for (int v : m.faces[i]) vf[v].push_back(static_cast<int>(i));
  for (size_t v = 0; v < nv; ++v) {
    const auto& fl = vf[v];
    if (fl.empty()) continue;
    std::vector<int> comp(fl.size(), -1);
    comp[0] = 0;
    bool grew = true;
    while (grew) {
      grew = false;
      for (size_t a = 0; a < fl.size(); ++a) {
        if (comp[a] < 0) continue;
        for (size_t b = 0; b < fl.size(); ++b) {
          if (comp[b] >= 0) continue;
          int shared = 0;
          for (int x : m.faces[fl[a]])
            for (int y : m.faces[fl[b]])
              if (x == y && x != static_cast<int>(v)) ++shared;
          if (shared) { comp[b] = 0; grew = true; }
        }
      }
    }
    for (int c : comp)
      if (c < 0) fail(first, "vertex " + std::to_string(v + 1) + " is non-manifold (its faces form several fans)");
  }
  // Connected components.
  std::vector<int> parent(nv);
  for (size_t v = 0; v < nv; ++v) parent[v] = static_cast<int>(v);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Tri& t : m.faces) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  size_t comps = 0;
  for (size_t v = 0; v < nv; ++v)
    if (find(static_cast<int>(v)) == static_cast<int>(v)) ++comps;
  if (comps > 1)
    fail(first, "the mesh has " + std::to_string(comps) +
                    " connected components; gv maps one component to one geometry image (split the input per component)");
}

}  // namespace gv
