// web_bench: frames/s of the web player's decoder (web/decoder.hpp over the model), built
// natively: the baseline beside which scripts/web_bench.sh prints the same code's frames/s in
// WebAssembly in Chromium. Decoding only, as the worker's bench message measures it: the whole
// stream from memory, `repeat` times, the frames copied out and nothing else.
//   web_bench FILE.gv [--lod K] [--repeat N]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "host/io.hpp"
#include "web/decoder.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help")) {
    std::printf("usage: web_bench FILE.gv [--lod K] [--repeat N]\n"
                "Decodes FILE.gv N times (default 3) at level of detail K (default 0) through the web\n"
                "player's decoder built natively and prints its frames/s.\n");
    return argc < 2 ? 2 : 0;
  }
  int lod = 0, repeat = 3;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    char* end = nullptr;
    const long v = std::strtol(argv[i + 1], &end, 10);
    if (*end || v < 0 || v > 1000) {
      std::fprintf(stderr, "web_bench: %s %s: a number 0..1000\n", argv[i], argv[i + 1]);
      return 2;
    }
    if (k == "--lod") lod = static_cast<int>(v);
    else if (k == "--repeat") repeat = static_cast<int>(v);
    else {
      std::fprintf(stderr, "web_bench: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  std::vector<uint8_t> s;
  try {
    s = gv::read_file(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "web_bench: %s\n", e.what());
    return 1;
  }
  GvwDecoder* d = gvw_create(lod, static_cast<uint32_t>(s.size()), 1025);
  uint8_t* p = d ? gvw_reserve(d, static_cast<uint32_t>(s.size())) : nullptr;
  if (!p) {
    std::fprintf(stderr, "web_bench: %s: cannot hold the stream\n", argv[1]);
    return 1;
  }
  std::memcpy(p, s.data(), s.size());
  gvw_commit(d, static_cast<uint32_t>(s.size()));
  gvw_finish(d);
  long frames = 0, errors = 0;
  int grid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < repeat; ++r) {
    gvw_seek(d, lod, 0);
    for (int32_t e; (e = gvw_next(d)) != kGvwEnd && e != kGvwNeedMore;) {
      if (e == kGvwFrame) ++frames, grid = gvw_frame_size(d);
      if (e == kGvwError) ++errors;
    }
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: native %.1f frames/s (%ld frames of %d² in %.0f ms, %ld errors)\n", argv[1], frames / (ms / 1000), frames,
              grid, ms, errors);
  gvw_destroy(d);
  return errors ? 1 : 0;
}
