#pragma once
/// @file pil_link.hpp
/// The processor-in-the-loop (PIL) link: fixed-size binary frames between the host, which runs
/// the plant, and the firmware, which runs examples/firmware_loop's control_task.hpp. Nothing
/// here touches hardware: the Cortex-M4F image (pil_main.cpp) feeds it bytes from a UART, the
/// host build (pil_host_node.cpp) from stdin. No heap, no exceptions, no I/O, no clock.
///
/// Wire format (little endian, IEEE 754 binary32; docs/embedded.md, "Processor in the loop"):
///
///   host -> firmware, 81 bytes:  A5 5A | type u8 | seq u32 | R f32[9] (row-major) | p f32[3] |
///                                V f32[6] | crc u16
///     type 'N': a navigation sample for control period seq (t = seq * period on the firmware)
///     type 'Q': stop (the payload is ignored); the firmware answers 'U' and halts
///   firmware -> host, 37 bytes:  A5 5A | type u8 | seq u32 | u f32[6] | fault u8 |
///                                saturated u8 | bad_frames u16 | crc u16
///     type 'U': the wrench of period seq (fault, saturated: firmware_loop::WrenchCommand)
///     type 'E': the last frame was bad; u = 0, fault = kLinkFault | reason, seq = last good seq
///     type 'H': hello after boot; seq = kProtocolVersion, u[0] = period (s),
///               fault = controller id (1: 1+, 2: 2+, 3: Controller 1), saturated = trajectory id
///               (1: helix, 2: pitch loop)
///
/// crc is CRC-16/CCITT-FALSE (polynomial 0x1021, initial value 0xFFFF) over every byte from
/// type to the end of the payload. It detects every error burst up to 16 bits, so a corrupted
/// byte never passes. A lost byte makes the frame complete one byte later, with the first byte
/// of whatever follows, and fail its check. After a failed check the receiver searches the bytes
/// it already holds for the next A5 5A, so it finds the next frame again without losing it.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "control_task.hpp"

namespace pil {

inline constexpr std::uint8_t kSync0 = 0xA5;
inline constexpr std::uint8_t kSync1 = 0x5A;
inline constexpr std::uint32_t kProtocolVersion = 1;
inline constexpr std::size_t kRequestSize = 2 + 1 + 4 + 18 * 4 + 2;   // 81 bytes
inline constexpr std::size_t kReplySize = 2 + 1 + 4 + 6 * 4 + 4 + 2;  // 37 bytes

/// Set in WrenchCommand-style fault bytes of 'E' replies: a link fault, not an auvtrack::Fault.
inline constexpr std::uint8_t kLinkFault = 0x80;
/// Reasons of a bad frame (ored with kLinkFault).
inline constexpr std::uint8_t kBadChecksum = 1;
inline constexpr std::uint8_t kBadType = 2;

namespace detail {
struct CrcTable {
  std::uint16_t v[256];
};
constexpr CrcTable make_crc_table() {
  CrcTable t{};
  for (unsigned i = 0; i < 256; ++i) {
    auto c = static_cast<std::uint16_t>(i << 8);
    for (int b = 0; b < 8; ++b) {
      c = static_cast<std::uint16_t>((c & 0x8000u) ? (c << 1) ^ 0x1021u : (c << 1));
    }
    t.v[i] = c;
  }
  return t;
}
inline constexpr CrcTable kCrcTable = make_crc_table();  // 512 B of flash, ~6 instructions/byte
}  // namespace detail

/// CRC-16/CCITT-FALSE of n bytes (check value: "123456789" -> 0x29B1).
inline std::uint16_t crc16(const std::uint8_t* data, std::size_t n) noexcept {
  std::uint16_t crc = 0xFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>((crc << 8) ^
                                     detail::kCrcTable.v[((crc >> 8) ^ data[i]) & 0xFFu]);
  }
  return crc;
}

/// A decoded host -> firmware frame.
struct Request {
  std::uint8_t type = 0;
  std::uint32_t seq = 0;
  float R[9] = {};
  float p[3] = {};
  float V[6] = {};
};

/// Assembles host -> firmware frames from a byte stream: hunts for the sync word, collects
/// kRequestSize bytes, checks type and CRC; after a bad frame it resynchronises on the bytes it
/// holds (see the file comment).
class Receiver {
 public:
  enum class Event : std::uint8_t { none, frame, bad_frame };

  /// Takes one received byte. On Event::frame, request() holds the decoded frame; on
  /// Event::bad_frame, reason() says why (kBadChecksum or kBadType).
  Event push(std::uint8_t byte) noexcept {
    buf_[n_++] = byte;
    if (!sync_prefix_ok()) {
      resync(1);
      return Event::none;
    }
    return n_ < kRequestSize ? Event::none : complete();
  }

  [[nodiscard]] const Request& request() const noexcept { return request_; }
  [[nodiscard]] std::uint8_t reason() const noexcept { return reason_; }

 private:
  /// A full buffer: checks the CRC and the type, decodes or resynchronises.
  Event complete() noexcept {
    const std::uint8_t type = buf_[2];
    std::uint16_t crc = 0;
    std::memcpy(&crc, &buf_[kRequestSize - 2], 2);
    if (crc != crc16(&buf_[2], kRequestSize - 4)) {
      reason_ = kBadChecksum;
    } else if (type != 'N' && type != 'Q') {
      reason_ = kBadType;
    } else {
      request_.type = type;
      std::memcpy(&request_.seq, &buf_[3], 4);
      std::memcpy(request_.R, &buf_[7], sizeof request_.R);
      std::memcpy(request_.p, &buf_[7 + 36], sizeof request_.p);
      std::memcpy(request_.V, &buf_[7 + 48], sizeof request_.V);
      n_ = 0;
      return Event::frame;
    }
    resync(1);
    return Event::bad_frame;
  }
  /// Whether the first bytes held can still start a frame (A5, then 5A).
  [[nodiscard]] bool sync_prefix_ok() const noexcept {
    return (n_ < 1 || buf_[0] == kSync0) && (n_ < 2 || buf_[1] == kSync1);
  }
  /// Drops bytes from the front, from `from` on, until what is left can start a frame.
  void resync(std::size_t from) noexcept {
    std::size_t k = from;
    for (; k < n_; ++k) {
      if (buf_[k] == kSync0 && (k + 1 == n_ || buf_[k + 1] == kSync1)) break;
    }
    std::memmove(buf_, buf_ + k, n_ - k);
    n_ -= k;
  }

  std::uint8_t buf_[kRequestSize] = {};
  std::size_t n_ = 0;
  Request request_;
  std::uint8_t reason_ = 0;
};

/// Writes one firmware -> host frame (kReplySize bytes) into out.
inline void encode_reply(std::uint8_t type, std::uint32_t seq, const float (&u)[6],
                         std::uint8_t fault, std::uint8_t saturated, std::uint16_t bad_frames,
                         std::uint8_t (&out)[kReplySize]) noexcept {
  out[0] = kSync0;
  out[1] = kSync1;
  out[2] = type;
  std::memcpy(&out[3], &seq, 4);
  std::memcpy(&out[7], u, 24);
  out[31] = fault;
  out[32] = saturated;
  std::memcpy(&out[33], &bad_frames, 2);
  const std::uint16_t crc = crc16(&out[2], kReplySize - 4);
  std::memcpy(&out[35], &crc, 2);
}

/// The firmware side of the link: one control task, driven by the frames it receives.
///
/// A good 'N' frame runs one firmware_loop::control_tick (the FixedRateController's update with
/// t = seq * period) and answers 'U'. A good frame with the seq of the last one answered gets
/// the same reply again without a step, so a frame sent again after a lost reply is harmless. A bad
/// frame answers 'E' with u = 0, fault = kLinkFault | reason: the controller does not step, so its
/// state is exactly that of the last good frame, and the next good frame resumes from there (the
/// same contract as a faulted update()).
template <class Task>
class Node {
 public:
  using S = typename Task::Scalar;
  static_assert(sizeof(S) == 4, "the wire format carries float");

  explicit Node(Task& task) noexcept : task_(task) {}

  /// The hello frame sent once after boot (see the file comment).
  void hello(std::uint8_t controller_id, std::uint8_t trajectory_id,
             std::uint8_t (&out)[kReplySize]) const noexcept {
    const float u[6] = {float(task_.period()), 0, 0, 0, 0, 0};
    encode_reply('H', kProtocolVersion, u, controller_id, trajectory_id, 0, out);
  }

  /// What handling one received byte produced.
  enum class Result : std::uint8_t { none, reply, reply_and_stop };

  /// Takes one received byte; on Result::reply (or reply_and_stop) out holds the reply to send.
  /// The per-byte path is only the receiver's; a completed frame goes to on_frame().
  Result push(std::uint8_t byte, std::uint8_t (&out)[kReplySize]) noexcept {
    const Receiver::Event event = rx_.push(byte);
    if (event == Receiver::Event::none) return Result::none;
    return on_frame(event, out);
  }

  [[nodiscard]] std::uint16_t bad_frames() const noexcept { return bad_frames_; }

 private:
  /// A completed frame, good or bad: the reply, and the controller step for a new 'N' frame.
  Result on_frame(Receiver::Event event, std::uint8_t (&out)[kReplySize]) noexcept {
    if (event == Receiver::Event::bad_frame) {
      ++bad_frames_;
      const float zero[6] = {0, 0, 0, 0, 0, 0};
      encode_reply('E', last_seq_, zero, std::uint8_t(kLinkFault | rx_.reason()), 0, bad_frames_,
                   out);
      return Result::reply;
    }
    const Request& r = rx_.request();
    if (r.type == 'Q') {
      encode_reply('U', r.seq, last_.u, last_.fault, last_.saturated, bad_frames_, out);
      return Result::reply_and_stop;
    }
    if (answered_ && r.seq == last_seq_) {
      // The same frame again (the host sent it again after a lost reply): the same reply, and
      // the controller does not step twice.
      encode_reply('U', r.seq, last_.u, last_.fault, last_.saturated, bad_frames_, out);
      return Result::reply;
    }
    firmware_loop::NavigationSample<S> nav;
    nav.t = S(r.seq) * task_.period();  // the firmware's clock: tick * period (as cortex_m4_main)
    std::memcpy(nav.R, r.R, sizeof nav.R);
    std::memcpy(nav.p, r.p, sizeof nav.p);
    std::memcpy(nav.V, r.V, sizeof nav.V);
    firmware_loop::control_tick(task_, nav, last_);
    last_seq_ = r.seq;
    answered_ = true;
    encode_reply('U', r.seq, last_.u, last_.fault, last_.saturated, bad_frames_, out);
    return Result::reply;
  }

  Task& task_;
  Receiver rx_;
  firmware_loop::WrenchCommand<S> last_{};
  std::uint32_t last_seq_ = 0;
  bool answered_ = false;  ///< a good 'N' frame has been answered (last_ and last_seq_ are set)
  std::uint16_t bad_frames_ = 0;
};

}  // namespace pil
