// gv web player: the model's stream decoder behind a C interface, for WebAssembly (web/worker.js
// calls it) and natively (bench/web_bench.cpp times the same code). The decoder keeps the
// stream's bytes, so that it can restart at an I-frame it has seen (seeking, a change of level of
// detail) without the caller sending them again. Every event is one call to gvw_next().
#pragma once

#include <cstddef>
#include <cstdint>

#ifdef __EMSCRIPTEN__
#include <emscripten/emscripten.h>
#define GVW_API extern "C" EMSCRIPTEN_KEEPALIVE
#else
#define GVW_API extern "C"
#endif

struct GvwDecoder;

// What gvw_next() found.
enum GvwEvent : int32_t {
  kGvwNeedMore = 0,  // every byte so far is consumed: append more, or finish
  kGvwFrame = 1,     // a decoded frame: gvw_frame_*
  kGvwError = 2,     // a packet that failed or a frame skipped until the next I-frame: gvw_error_*
  kGvwSequence = 3,  // a sequence header that was accepted: gvw_seq_*
  kGvwEnd = 4,       // the stream has ended (footer, or finish() and nothing left)
};

// max_bytes bounds the stream the decoder keeps; max_grid the grid side N it accepts (both
// limits of §13.1: a stream beyond them is refused with an error, never allocated).
GVW_API GvwDecoder* gvw_create(int32_t lod, uint32_t max_bytes, int32_t max_grid);
GVW_API void gvw_destroy(GvwDecoder* d);
// Room for `len` more bytes of the stream: the caller writes them there, then commits them.
// nullptr if the stream would pass max_bytes (the error text says so).
GVW_API uint8_t* gvw_reserve(GvwDecoder* d, uint32_t len);
GVW_API void gvw_commit(GvwDecoder* d, uint32_t len);
// Nothing follows the bytes appended so far.
GVW_API void gvw_finish(GvwDecoder* d);
GVW_API uint32_t gvw_bytes(const GvwDecoder* d);
// Decodes until one event.
GVW_API int32_t gvw_next(GvwDecoder* d);
// Restarts decoding at level of detail `lod` from the last I-frame seen whose display index is
// at most `display` (from the stream's start if there is none). Returns that I-frame's display
// index, or -1 when it restarts from the start.
GVW_API int32_t gvw_seek(GvwDecoder* d, int32_t lod, uint32_t display);

// The frame of the last kGvwFrame: display index, type (0 I, 1 P, 2 B), grid side m at the
// decoded level of detail, m*m samples per channel as int16 (x plane, then y, then z, each
// row-major: docs/bitstream.md §14), the packet's stream offset and size in bytes.
GVW_API uint32_t gvw_frame_display(const GvwDecoder* d);
GVW_API int32_t gvw_frame_type(const GvwDecoder* d);
GVW_API int32_t gvw_frame_size(const GvwDecoder* d);
GVW_API const int16_t* gvw_frame_samples(const GvwDecoder* d);
GVW_API uint32_t gvw_frame_offset(const GvwDecoder* d);
GVW_API uint32_t gvw_frame_bytes(const GvwDecoder* d);
GVW_API uint32_t gvw_frame_sequence(const GvwDecoder* d);  // index of its sequence in the stream

// The triangles of an m x m grid (§14, model/output.hpp): 3 * 2 (m-1)^2 vertex indices, vertex
// (r, c) being r*m + c; valid until the next call. nullptr unless 2 <= m <= the player's grid.
GVW_API const uint32_t* gvw_grid_index(GvwDecoder* d, int32_t m);

// The sequence of the last kGvwSequence (and of every frame after it): grid side N, levels L,
// the level of detail decoded, frames per second, the informative frame count, and §4.3's
// dequantization, coordinate = (origin + sample * step) * 2^-exponent, per channel.
GVW_API int32_t gvw_seq_grid(const GvwDecoder* d);
GVW_API int32_t gvw_seq_levels(const GvwDecoder* d);
GVW_API int32_t gvw_seq_lod(const GvwDecoder* d);
GVW_API double gvw_seq_fps(const GvwDecoder* d);
GVW_API uint32_t gvw_seq_frames(const GvwDecoder* d);
GVW_API double gvw_seq_origin(const GvwDecoder* d, int32_t channel);  // origin * 2^-exponent
GVW_API double gvw_seq_step(const GvwDecoder* d, int32_t channel);    // step * 2^-exponent

// The error of the last kGvwError: the stream offset of the packet, whether the frame was
// skipped while waiting for an I-frame, and a sentence naming the element at fault.
GVW_API uint32_t gvw_error_offset(const GvwDecoder* d);
GVW_API int32_t gvw_error_skipped(const GvwDecoder* d);
GVW_API const char* gvw_error_text(const GvwDecoder* d);
// Why gvw_reserve returned nullptr, or gvw_create refused.
GVW_API const char* gvw_last_error(const GvwDecoder* d);
