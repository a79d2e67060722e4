// Stage boundary probes: named points between the stages of a computation
// (the stereo pipeline, a GESTALT step) where the live buffers one stage
// hands to the next are shown to whoever asks.
//
// A computation that offers boundaries documents a table of stable stage and
// buffer names in its header and, at each boundary, calls every probe of the
// list it was given with a StageBuffer per buffer. The bytes are MUTABLE and
// are the real buffer the next stage reads: a probe may read them (tracing,
// digests of intermediate results) or change them (an injector flipping a
// bit), and the computation continues with what is there. A probe must not
// resize or free anything, and must keep `bytes` only for the duration of
// the call.
//
// The list costs nothing when empty: a computation asks `empty()` before it
// describes any buffer, so without probes it runs exactly as it would
// without this seam. Nothing here knows about faults, processes or sockets.
//
// Threading: a StageProbes list is not changed while a computation uses it;
// probes are called on the thread running the computation, one boundary at a
// time, in the documented order. A list shared by computations running at
// once has its probes called from several threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace ftsim {

/// What one element of a stage buffer is.
enum class StageElement : std::uint8_t { kU8, kS16, kU32, kS32, kF32, kF64, kRecord };

/// One live buffer at a stage boundary: a 2-D block of `rows` rows of
/// `row_bytes` bytes, `stride` bytes apart (`stride` = `row_bytes` for a
/// contiguous buffer). `bytes` spans from the first byte of row 0 to the end
/// of the last row; bytes between row_bytes and stride (row padding) are not
/// part of the buffer's value.
struct StageBuffer {
  std::string_view stage;   ///< boundary name, e.g. "filter"
  std::string_view buffer;  ///< buffer name at that boundary, e.g. "disparity"
  std::span<std::byte> bytes;
  StageElement element = StageElement::kU8;
  std::size_t element_size = 1;  ///< [bytes] of one element (one channel)
  std::size_t rows = 1;
  std::size_t row_bytes = 0;  ///< [bytes] of elements in one row
  std::size_t stride = 0;     ///< [bytes] from one row to the next
  /// Which repetition of a boundary that fires more than once per run (e.g.
  /// the band row of a per-row boundary); -1 for a boundary that fires once.
  std::int64_t index = -1;

  /// Bytes that hold the buffer's value (rows × row_bytes).
  std::size_t valueBytes() const { return rows * row_bytes; }
  /// Offset in `bytes` of value byte `i` (0 ≤ i < valueBytes()).
  std::size_t offsetOf(std::size_t i) const { return (i / row_bytes) * stride + i % row_bytes; }
};

/// The StageElement of a C++ element type.
template <class T>
constexpr StageElement stageElementOf() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return StageElement::kU8;
  if constexpr (std::is_same_v<T, std::int16_t>) return StageElement::kS16;
  if constexpr (std::is_same_v<T, std::uint32_t>) return StageElement::kU32;
  if constexpr (std::is_same_v<T, std::int32_t>) return StageElement::kS32;
  if constexpr (std::is_same_v<T, float>) return StageElement::kF32;
  if constexpr (std::is_same_v<T, double>) return StageElement::kF64;
  return StageElement::kRecord;
}

/// A contiguous buffer of trivially copyable elements as one row.
template <class T>
requires std::is_trivially_copyable_v<T> StageBuffer contiguousStageBuffer(std::string_view stage,
                                                                           std::string_view buffer,
                                                                           std::span<T> elements) {
  StageBuffer b;
  b.stage = stage;
  b.buffer = buffer;
  b.bytes = std::as_writable_bytes(elements);
  b.element = stageElementOf<T>();
  b.element_size = sizeof(T);
  b.row_bytes = b.stride = b.bytes.size();
  return b;
}

/// A list of probes, called in the order they were added.
class StageProbes {
 public:
  using Probe = std::function<void(const StageBuffer&)>;

  StageProbes() = default;
  explicit StageProbes(Probe p) { add(std::move(p)); }

  /// The empty list (the default argument of computations with boundaries).
  static const StageProbes& none() {
    static const StageProbes kNone;
    return kNone;
  }

  void add(Probe p) { probes_.push_back(std::move(p)); }
  bool empty() const { return probes_.empty(); }

  /// Shows `b` to every probe.
  void operator()(const StageBuffer& b) const {
    for (const Probe& p : probes_) p(b);
  }

 private:
  std::vector<Probe> probes_;
};

}  // namespace ftsim
