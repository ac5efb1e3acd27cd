// hostile_stream: the stream an attacker would send to a decoder's memory and time: one sequence
// header asking for grid N with P x P patches and overlap O (the largest the syntax allows:
// 4097, 16, 256), followed by K I-frames with empty payloads (about 53 bytes each). With
// /usr/bin/time it measures what decoding such a stream costs under the limits (issue #9).
//   hostile_stream N P O K OUT.gv
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "host/io.hpp"
#include "host/encoder.hpp"
#include "model/syntax_enc.hpp"

int main(int argc, char** argv) {
  using namespace gv;
  if (argc != 6) {
    std::fprintf(stderr, "usage: hostile_stream N P O K OUT.gv\n");
    return 2;
  }
  try {
    SequenceParams sp;
    sp.n = std::atoi(argv[1]);
    sp.patch_grid = std::atoi(argv[2]);
    sp.overlap = std::atoi(argv[3]);
    const long k = std::atol(argv[4]);
    if (sp.n < 9 || sp.n > kMaxGrid || default_levels(sp.n) < 1 || sp.patch_grid < 1 || sp.patch_grid > kMaxPatchGrid ||
        sp.overlap < 0 || sp.overlap > kMaxOverlap || k < 0 || k > 10000000)
      throw std::runtime_error("N must be c*2^L+1 in 9..4097, P 1..16, O 0..256, K 0..10^7");
    sp.levels = default_levels(sp.n);
    sp.frame_count = static_cast<uint32_t>(k);
    check_output(argv[5], {}, false);
    std::vector<uint8_t> s;
    append_packet(s, PacketType::kSequence, write_sequence_payload(sp));
    for (long f = 0; f < k; ++f) {
      FrameParams fp;
      fp.display = static_cast<uint32_t>(f);
      append_packet(s, PacketType::kFrame, write_frame_payload(fp));
    }
    write_file_atomic(argv[5], s);
    std::printf("%s: %dx%d, %dx%d patches, overlap %d, %ld empty I-frames, %zu bytes\n", argv[5], sp.n, sp.n,
                sp.patch_grid, sp.patch_grid, sp.overlap, k, s.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hostile_stream: %s\n", e.what());
    return 1;
  }
  return 0;
}
