// The Python module `gv` (pybind11) over libgv (lib/gv/gv.hpp):
//   import gv
//   frames = gv.decode("anim.gv")              # display order: (F, 3, n, n) int16 and more
//   for f in gv.Reader("anim.gv", lod=1): ...  # decode order, frame by frame
//   data = gv.encode(faces, positions, bpv=4)  # faces (T, 3) int, positions (F, V, 3) float
//   e = gv.evaluate(faces, positions, data)    # L2 and Hausdorff per frame, bpvf
// Failures raise gv.Error with the message of the C++ library (the file and the element named).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>

#include "gv/gv.hpp"

namespace py = pybind11;

namespace {

py::array_t<int16_t> samples_array(const gv::VideoFrame& f) {
  py::array_t<int16_t> a({3, f.n, f.n});
  std::memcpy(a.mutable_data(), f.samples.data(), f.samples.size() * sizeof(int16_t));
  return a;
}

py::array_t<float> positions_array(const gv::VideoFrame& f) {
  const std::vector<float> p = f.positions();
  py::array_t<float> a({f.n * f.n, 3});
  std::memcpy(a.mutable_data(), p.data(), p.size() * sizeof(float));
  return a;
}

// faces (T, 3) integers and positions (F, V, 3) reals as a gv::Animation.
gv::Animation animation(const py::array_t<int64_t, py::array::c_style | py::array::forcecast>& faces,
                        const py::array_t<double, py::array::c_style | py::array::forcecast>& positions) {
  if (faces.ndim() != 2 || faces.shape(1) != 3) throw gv::Error("faces: want an array of shape (T, 3)");
  if (positions.ndim() != 3 || positions.shape(2) != 3) throw gv::Error("positions: want an array of shape (F, V, 3)");
  gv::Animation a;
  const int64_t* t = faces.data();
  for (py::ssize_t i = 0; i < faces.shape(0); ++i) {
    std::array<int, 3> f{};
    for (int k = 0; k < 3; ++k) {
      const int64_t v = t[3 * i + k];
      if (v < 0 || v >= positions.shape(1))
        throw gv::Error("faces: face " + std::to_string(i) + " names vertex " + std::to_string(v) + " of " +
                        std::to_string(positions.shape(1)));
      f[k] = static_cast<int>(v);
    }
    a.faces.push_back(f);
  }
  const double* p = positions.data();
  const py::ssize_t nv = positions.shape(1);
  for (py::ssize_t fr = 0; fr < positions.shape(0); ++fr) {
    std::vector<std::array<double, 3>> v(static_cast<size_t>(nv));
    for (py::ssize_t i = 0; i < nv; ++i) v[i] = {p[(fr * nv + i) * 3], p[(fr * nv + i) * 3 + 1], p[(fr * nv + i) * 3 + 2]};
    a.frames.push_back(std::move(v));
  }
  return a;
}

py::dict sequence_dict(const gv::Sequence& s) {
  py::dict d;
  d["index"] = s.index;
  d["offset"] = s.offset;
  d["grid"] = s.grid;
  d["decoded_grid"] = s.decoded_grid;
  d["levels"] = s.levels;
  d["filter"] = s.filter;
  d["bit_depth"] = s.bit_depth;
  d["patch_grid"] = s.patch_grid;
  d["overlap"] = s.overlap;
  d["frame_count"] = s.frame_count;
  d["fps"] = py::make_tuple(s.fps_num, s.fps_den);
  d["origin"] = py::make_tuple(s.origin[0], s.origin[1], s.origin[2]);
  d["step"] = py::make_tuple(s.step[0], s.step[1], s.step[2]);
  d["exponent"] = s.exponent;
  return d;
}

}  // namespace

PYBIND11_MODULE(gv, m) {
  m.doc() = "gv: geometry videos (.gv): decode to NumPy arrays with the bit-exact reference decoder, encode mesh animations, "
            "evaluate the L2 shape distance";
  m.attr("__version__") = gv::version();
  m.attr("bitstream_version") = gv::bitstream_version();
  py::register_exception<gv::Error>(m, "Error", PyExc_RuntimeError);

  py::class_<gv::VideoFrame>(m, "Frame", "One decoded frame")
      .def_readonly("sequence", &gv::VideoFrame::sequence)
      .def_readonly("display", &gv::VideoFrame::display, "its position in display order")
      .def_property_readonly("type", [](const gv::VideoFrame& f) { return std::string(1, f.type); }, "'I', 'P' or 'B'")
      .def_readonly("n", &gv::VideoFrame::n, "samples a side")
      .def_property_readonly("samples", &samples_array, "the x, y, z planes: int16 array (3, n, n)")
      .def_property_readonly("positions", &positions_array, "the n*n vertices: float32 array (n*n, 3)")
      .def("md5", &gv::VideoFrame::md5, "MD5 of the samples (gv decode --md5)");

  py::class_<gv::Reader>(m, "Reader", "A stream decoded frame by frame, in decode order")
      .def(py::init([](const std::string& path, int lod) { return gv::Reader::open(path, lod); }), py::arg("path"),
           py::arg("lod") = 0)
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__",
           [](gv::Reader& r) {
             gv::VideoFrame f;
             if (!r.next(f)) throw py::stop_iteration();
             return f;
           })
      .def_property_readonly("sequences",
                             [](const gv::Reader& r) {
                               py::list l;
                               for (const gv::Sequence& s : r.sequences()) l.append(sequence_dict(s));
                               return l;
                             })
      .def_property_readonly("damage",
                             [](const gv::Reader& r) {
                               py::list l;
                               for (const gv::Damage& d : r.damage())
                                 l.append(py::make_tuple(d.offset, d.skipped, d.message));
                               return l;
                             },
                             "(byte offset, skipped, message) of each corrupt packet or skipped frame")
      .def("missing", &gv::Reader::missing, py::arg("sequence") = 0);

  m.def(
      "decode",
      [](const std::string& path, int lod) {
        const std::vector<gv::VideoFrame> frames = gv::decode(path, lod);
        const int n = frames.empty() ? 0 : frames[0].n;
        py::array_t<int16_t> samples({static_cast<py::ssize_t>(frames.size()), py::ssize_t{3}, py::ssize_t{n}, py::ssize_t{n}});
        py::array_t<float> positions({static_cast<py::ssize_t>(frames.size()), py::ssize_t{n} * n, py::ssize_t{3}});
        py::array_t<uint32_t> display(static_cast<py::ssize_t>(frames.size()));
        py::list types;
        for (size_t k = 0; k < frames.size(); ++k) {
          std::memcpy(samples.mutable_data() + k * frames[k].samples.size(), frames[k].samples.data(),
                      frames[k].samples.size() * sizeof(int16_t));
          const std::vector<float> p = frames[k].positions();
          std::memcpy(positions.mutable_data() + k * p.size(), p.data(), p.size() * sizeof(float));
          display.mutable_data()[k] = frames[k].display;
          types.append(std::string(1, frames[k].type));
        }
        py::dict d;
        d["display"] = display;
        d["types"] = types;
        d["samples"] = samples;
        d["positions"] = positions;
        return d;
      },
      py::arg("path"), py::arg("lod") = 0,
      "The frames of a one-sequence stream in display order: a dict of display (F,), types, samples (F, 3, n, n) "
      "int16 and positions (F, n*n, 3) float32. Raises gv.Error on a damaged stream.");

  m.def("read_animation",
        [](const std::string& input) {
          const gv::Animation a = gv::read_animation(input);
          py::array_t<int32_t> faces({static_cast<py::ssize_t>(a.faces.size()), py::ssize_t{3}});
          for (size_t i = 0; i < a.faces.size(); ++i)
            for (int k = 0; k < 3; ++k) faces.mutable_data()[3 * i + k] = a.faces[i][k];
          const py::ssize_t nv = a.frames.empty() ? 0 : static_cast<py::ssize_t>(a.frames[0].size());
          py::array_t<double> pos({static_cast<py::ssize_t>(a.frames.size()), nv, py::ssize_t{3}});
          for (size_t f = 0; f < a.frames.size(); ++f)
            for (py::ssize_t i = 0; i < nv; ++i)
              for (int k = 0; k < 3; ++k) pos.mutable_data()[(f * nv + i) * 3 + k] = a.frames[f][i][k];
          return py::make_tuple(faces, pos);
        },
        py::arg("input"), "A mesh animation as gv prepare reads it: (faces (T, 3) int32, positions (F, V, 3) float64)");

  static const gv::EncodeOptions kEncode;
  m.def(
      "encode",
      [](py::array_t<int64_t, py::array::c_style | py::array::forcecast> faces,
         py::array_t<double, py::array::c_style | py::array::forcecast> positions, int size, double bpv, double quality,
         bool lossless, int gop, int bframes, double pbits, double bbits, int patches, const std::string& predict,
         const std::string& filter, const std::string& stretch, bool repeats,
         const std::string& allocate) {
        gv::EncodeOptions o;
        o.size = size;
        o.bpv = bpv;
        o.quality = quality;
        o.lossless = lossless;
        o.gop = gop;
        o.bframes = bframes;
        o.pbits = pbits;
        o.bbits = bbits;
        o.patches = patches;
        o.predict = predict;
        o.filter = filter;
        o.stretch = stretch;
        o.repeats = repeats;
        o.allocate = allocate;
        const gv::Animation a = animation(faces, positions);
        std::vector<uint8_t> s;
        {
          py::gil_scoped_release release;
          s = gv::encode(a, o);
        }
        return py::bytes(reinterpret_cast<const char*>(s.data()), s.size());
      },
      // The defaults are the library's, which are gv encode's.
      py::arg("faces"), py::arg("positions"), py::arg("size") = kEncode.size, py::arg("bpv") = kEncode.bpv,
      py::arg("quality") = kEncode.quality, py::arg("lossless") = kEncode.lossless, py::arg("gop") = kEncode.gop,
      py::arg("bframes") = kEncode.bframes, py::arg("pbits") = kEncode.pbits, py::arg("bbits") = kEncode.bbits,
      py::arg("patches") = kEncode.patches, py::arg("predict") = kEncode.predict, py::arg("filter") = kEncode.filter,
      py::arg("stretch") = kEncode.stretch, py::arg("repeats") = kEncode.repeats,
      py::arg("allocate") = kEncode.allocate,
      "Prepares and encodes a mesh animation with gv encode's defaults: faces (T, 3), positions (F, V, 3). size 0: "
      "257 or 513 chosen as gv prepare --size auto; pbits 0: the P-frame share of 0.2, 0.25, 0.3 with the least "
      "sample error; allocate 'slope' (each P- and B-frame cut at one rate-distortion slope where that keeps the rate "
      "with less error) or 'shares'. Returns the .gv stream as bytes.");

  m.def(
      "evaluate",
      [](py::array_t<int64_t, py::array::c_style | py::array::forcecast> faces,
         py::array_t<double, py::array::c_style | py::array::forcecast> positions, py::bytes stream, int samples) {
        const std::string s = stream;
        const gv::Animation a = animation(faces, positions);
        const gv::Evaluation e = gv::evaluate(a, std::vector<uint8_t>(s.begin(), s.end()), samples);
        py::array_t<double> l2(static_cast<py::ssize_t>(e.frames.size())), h(static_cast<py::ssize_t>(e.frames.size()));
        for (size_t k = 0; k < e.frames.size(); ++k) {
          l2.mutable_data()[k] = e.frames[k].l2_e4;
          h.mutable_data()[k] = e.frames[k].hausdorff_e4;
        }
        py::dict d;
        d["l2_e4"] = l2;
        d["hausdorff_e4"] = h;
        d["mean_l2_e4"] = e.mean_l2_e4;
        d["mean_hausdorff_e4"] = e.mean_hausdorff_e4;
        d["bpvf"] = e.bpvf;
        d["original_connectivity"] = e.original_connectivity;
        return d;
      },
      py::arg("faces"), py::arg("positions"), py::arg("stream"), py::arg("samples") = 40000,
      "Decodes `stream` and measures it against the original (gv eval): L2 and Hausdorff per frame (x 1e-4 of the "
      "first frame's bounding-box diagonal), their means and bits per vertex per frame.");
}
