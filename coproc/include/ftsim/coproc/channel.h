// A framed, bidirectional message channel over one stream connection (Unix
// domain or TCP), on Boost.Asio.
//
// One Channel per connection, Asio chat-server style: a read chain (header →
// body → header …) that checks every header against the payload cap before
// reading the body and every body against its CRC, and a queued writer that
// sends encoded frames one at a time in order. The first framing error, EOF
// or I/O error closes the channel and reports why, once.
//
// Channel is an interface so that fault injectors can wrap a real one
// (LevelDB's EnvWrapper idea): ChannelWrapper forwards everything, and a
// subclass overrides sendEncoded() to corrupt, drop or delay frames in
// transit (peekHeader() in frame.h tells which message a frame is). Inbound,
// an InboundTap sees each received frame's raw bytes before any check, so a
// bit it flips is caught (or missed) by the same checks as one flipped on
// the wire.
//
// Threading: all calls and callbacks happen on the thread running the
// channel's io_context.
#pragma once

#include <array>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange
// clang-format off
#include <boost/asio.hpp>
// clang-format on
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>

#include "ftsim/coproc/frame.h"

namespace ftsim::coproc {

/// Why a channel closed.
enum class CloseReason : std::uint8_t {
  kEof,         ///< the peer closed the connection
  kIoError,     ///< a read or write failed
  kFrameError,  ///< the peer sent a frame that failed its checks
  kLocal,       ///< close() was called on this side
};

std::string_view toString(CloseReason r);

/// Which bytes of a received frame an InboundTap is shown.
enum class InboundPart : std::uint8_t {
  kHeader,   ///< the 24 header bytes, before they are parsed and checked
  kPayload,  ///< the payload, before its CRC check
};

/// Sees and may change the raw bytes of every received frame: first its
/// header (`header` null), then — if the header passed its checks — its
/// payload (`header` the parsed header). Called on the channel's thread.
using InboundTap =
    std::function<void(InboundPart part, std::span<std::uint8_t> bytes, const FrameHeader* header)>;

class Channel {
 public:
  using FrameHandler = std::function<void(Frame)>;
  /// Called once; `frame_error` is set for kFrameError.
  using CloseHandler =
      std::function<void(CloseReason, std::optional<FrameError> frame_error, std::string detail)>;

  virtual ~Channel() = default;
  /// Starts reading; frames and the close go to the handlers.
  virtual void start(FrameHandler on_frame, CloseHandler on_close) = 0;
  /// Queues an encoded frame (see encodeFrame) for sending.
  virtual void sendEncoded(Bytes frame) = 0;
  /// Closes the connection; pending writes are dropped.
  virtual void close() = 0;
  /// Closes the connection once every queued frame has been written.
  virtual void closeAfterFlush() = 0;
  virtual bool isOpen() const = 0;
  /// Installs `tap` on the received bytes (replacing any earlier one; an
  /// empty function removes it). Call before start() to see every frame.
  virtual void setInboundTap(InboundTap tap) = 0;

  /// Encodes and queues one message.
  void send(MessageType type, std::uint64_t job_id, Bytes payload) {
    sendEncoded(encodeFrame({type, job_id, std::move(payload)}));
  }
  /// Queues one message whose payload is held as parts (see MessageParts);
  /// the bytes on the wire are the same as send() of the contiguous payload.
  /// This default builds the contiguous frame and goes through
  /// sendEncoded(), so a wrapper (fault injector) sees every frame; the
  /// socket channel overrides it to write header, head and the shared body
  /// without copying the body.
  virtual void sendParts(MessageType type, std::uint64_t job_id, const MessageParts& parts) {
    sendEncoded(encodeFrame(type, job_id, parts));
  }
};

/// Forwards every call to an inner channel; injectors override what they need.
class ChannelWrapper : public Channel {
 public:
  explicit ChannelWrapper(std::shared_ptr<Channel> inner) : inner_(std::move(inner)) {}
  void start(FrameHandler f, CloseHandler c) override { inner_->start(std::move(f), std::move(c)); }
  void sendEncoded(Bytes frame) override { inner_->sendEncoded(std::move(frame)); }
  void close() override { inner_->close(); }
  void closeAfterFlush() override { inner_->closeAfterFlush(); }
  bool isOpen() const override { return inner_->isOpen(); }
  void setInboundTap(InboundTap tap) override { inner_->setInboundTap(std::move(tap)); }

 protected:
  Channel& inner() { return *inner_; }

 private:
  std::shared_ptr<Channel> inner_;
};

/// The real channel over an Asio stream socket.
template <class Socket>
class SocketChannel : public Channel, public std::enable_shared_from_this<SocketChannel<Socket>> {
 public:
  SocketChannel(Socket socket, std::uint32_t max_payload)
      : socket_(std::move(socket)), max_payload_(max_payload) {
    // Local (Unix-domain) connections: a send buffer that holds a whole
    // navigation job or result (~1 MB) lets a frame cross in one or two
    // wake-ups of the reader instead of one per default-sized buffer
    // (~200 KB), each a context switch on a busy host. The kernel caps the
    // size (net.core.wmem_max); failure leaves the default. TCP keeps the
    // kernel's autotuning.
    if constexpr (std::is_same_v<typename Socket::protocol_type,
                                 boost::asio::local::stream_protocol>) {
      boost::system::error_code ignored;
      socket_.set_option(boost::asio::socket_base::send_buffer_size(kLocalSendBuffer), ignored);
    }
  }

  void start(FrameHandler on_frame, CloseHandler on_close) override {
    on_frame_ = std::move(on_frame);
    on_close_ = std::move(on_close);
    readHeader();
  }

  void sendEncoded(Bytes frame) override {
    if (closed_) return;
    out_.push_back(Outgoing{std::move(frame), {}, {}, nullptr});
    if (out_.size() == 1) writeNext();
  }

  // Gather write: the header, the head and the shared body go out as one
  // buffer sequence; the body is referenced, not copied.
  void sendParts(MessageType type, std::uint64_t job_id, const MessageParts& parts) override {
    if (closed_) return;
    out_.push_back(
        Outgoing{{},
                 encodeHeader(type, job_id, static_cast<std::uint32_t>(parts.size()), parts.crc),
                 parts.head,
                 parts.body});
    if (out_.size() == 1) writeNext();
  }

  void close() override { shutdown(CloseReason::kLocal, std::nullopt, "closed locally"); }
  void closeAfterFlush() override {
    if (out_.empty())
      close();
    else
      close_when_flushed_ = true;
  }
  bool isOpen() const override { return !closed_; }
  void setInboundTap(InboundTap tap) override { tap_ = std::move(tap); }

 private:
  void readHeader() {
    auto self = this->shared_from_this();
    boost::asio::async_read(socket_, boost::asio::buffer(header_),
                            [self](const boost::system::error_code& ec, std::size_t) {
                              if (ec) return self->ioFailed(ec);
                              if (self->tap_)
                                self->tap_(InboundPart::kHeader, self->header_, nullptr);
                              const HeaderResult h = parseHeader(self->header_, self->max_payload_);
                              if (h.error)
                                return self->shutdown(CloseReason::kFrameError, h.error,
                                                      std::string(toString(*h.error)));
                              self->readBody(h.header);
                            });
  }

  void readBody(const FrameHeader& header) {
    body_.resize(header.payload_len);
    auto self = this->shared_from_this();
    boost::asio::async_read(socket_, boost::asio::buffer(body_),
                            [self, header](const boost::system::error_code& ec, std::size_t) {
                              if (ec) return self->ioFailed(ec);
                              if (self->tap_)
                                self->tap_(InboundPart::kPayload, self->body_, &header);
                              if (const auto e = verifyPayload(header, self->body_))
                                return self->shutdown(CloseReason::kFrameError, e,
                                                      std::string(toString(*e)));
                              Frame f{header.type, header.job_id, std::move(self->body_)};
                              self->body_ = {};
                              if (self->on_frame_) self->on_frame_(std::move(f));
                              if (!self->closed_) self->readHeader();
                            });
  }

  void writeNext() {
    auto self = this->shared_from_this();
    const Outgoing& o = out_.front();
    std::array<boost::asio::const_buffer, 3> bufs = {
        boost::asio::buffer(o.bytes), boost::asio::const_buffer(), {}};
    if (o.body)
      bufs = {boost::asio::buffer(o.header), boost::asio::buffer(o.head),
              boost::asio::buffer(*o.body)};
    boost::asio::async_write(socket_, bufs,
                             [self](const boost::system::error_code& ec, std::size_t) {
                               if (ec) return self->ioFailed(ec);
                               if (self->closed_) return;
                               self->out_.pop_front();
                               if (!self->out_.empty())
                                 self->writeNext();
                               else if (self->close_when_flushed_)
                                 self->close();
                             });
  }

  void ioFailed(const boost::system::error_code& ec) {
    if (ec == boost::asio::error::eof || ec == boost::asio::error::connection_reset ||
        ec == boost::asio::error::broken_pipe)
      shutdown(CloseReason::kEof, std::nullopt, ec.message());
    else if (ec != boost::asio::error::operation_aborted)
      shutdown(CloseReason::kIoError, std::nullopt, ec.message());
  }

  void shutdown(CloseReason why, std::optional<FrameError> fe, std::string detail) {
    if (closed_) return;
    closed_ = true;  // queued frames stay alive until the channel goes: a write may be in flight
    boost::system::error_code ignored;
    socket_.shutdown(Socket::shutdown_both, ignored);
    socket_.close(ignored);
    if (on_close_) {
      auto cb = std::move(on_close_);
      on_close_ = nullptr;
      cb(why, fe, std::move(detail));
    }
    on_frame_ = nullptr;
  }

  static constexpr int kLocalSendBuffer = 4 << 20;  // [bytes]
  Socket socket_;
  std::uint32_t max_payload_;
  std::array<std::uint8_t, kHeaderSize> header_{};
  Bytes body_;
  // A queued frame: a whole encoded frame (`bytes`), or one sent as parts
  // (`body` set): `header`, then `head` and the shared `body`.
  struct Outgoing {
    Bytes bytes;
    std::array<std::uint8_t, kHeaderSize> header;
    Bytes head;
    std::shared_ptr<const Bytes> body;
  };
  std::deque<Outgoing> out_;
  bool closed_ = false;
  bool close_when_flushed_ = false;
  FrameHandler on_frame_;
  CloseHandler on_close_;
  InboundTap tap_;
};

template <class Socket>
std::shared_ptr<Channel> makeSocketChannel(Socket socket,
                                           std::uint32_t max_payload = kDefaultMaxPayload) {
  return std::make_shared<SocketChannel<Socket>>(std::move(socket), max_payload);
}

}  // namespace ftsim::coproc
