#pragma once
// Result and error types for real-time and device paths (no exceptions, no allocation).
//
// An Error carries a machine-readable code, the errno when the OS gave one, and a message
// that must point at storage outliving the Error (a string literal, or a buffer owned by
// the driver that produced it). Copying an Error never allocates.

#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

namespace ge::core {

enum class ErrorCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,  // caller passed something outside the contract
  kOutOfRange,       // a value outside its allowed range
  kTimeout,          // no answer within the time allowed
  kWouldBlock,       // nothing there right now; try again later
  kDisconnected,     // the device went away (unplugged, link lost)
  kIo,               // the OS reported an I/O error (see os_errno)
  kBadData,          // bytes from outside failed a check (CRC, framing, range)
  kDeviceFault,      // the device reports a fault of its own
  kExhausted,        // a fixed-capacity resource is empty or full
  kNotSupported,     // the device or build cannot do this
  kStopped,          // the component has been stopped
};

[[nodiscard]] constexpr const char* to_string(ErrorCode c) noexcept {
  switch (c) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kInvalidArgument: return "invalid argument";
    case ErrorCode::kOutOfRange: return "out of range";
    case ErrorCode::kTimeout: return "timeout";
    case ErrorCode::kWouldBlock: return "would block";
    case ErrorCode::kDisconnected: return "disconnected";
    case ErrorCode::kIo: return "I/O error";
    case ErrorCode::kBadData: return "bad data";
    case ErrorCode::kDeviceFault: return "device fault";
    case ErrorCode::kExhausted: return "exhausted";
    case ErrorCode::kNotSupported: return "not supported";
    case ErrorCode::kStopped: return "stopped";
  }
  return "unknown error";
}

struct Error {
  ErrorCode code = ErrorCode::kOk;
  int os_errno = 0;          // errno from the OS call that failed, 0 when none
  const char* message = "";  // static or owner-held text; never freed by Error

  [[nodiscard]] constexpr bool operator==(const Error& o) const noexcept {
    return code == o.code && os_errno == o.os_errno;
  }
};

[[nodiscard]] constexpr Error make_error(ErrorCode code, const char* message,
                                         int os_errno = 0) noexcept {
  return Error{code, os_errno, message};
}

// Result<T>: either a value or an Error. [[nodiscard]] so a device error cannot be dropped
// silently. T must be nothrow-movable: this type is used where exceptions are off.
template <typename T>
class [[nodiscard]] Result {
  static_assert(std::is_nothrow_move_constructible_v<T>);

 public:
  constexpr Result(T value) noexcept : ok_(true) { new (&storage_.value) T(std::move(value)); }
  constexpr Result(Error error) noexcept : ok_(false) { new (&storage_.error) Error(error); }

  constexpr Result(const Result& o) noexcept(std::is_nothrow_copy_constructible_v<T>) : ok_(o.ok_) {
    if (ok_)
      new (&storage_.value) T(o.storage_.value);
    else
      new (&storage_.error) Error(o.storage_.error);
  }
  constexpr Result(Result&& o) noexcept : ok_(o.ok_) {
    if (ok_)
      new (&storage_.value) T(std::move(o.storage_.value));
    else
      new (&storage_.error) Error(o.storage_.error);
  }
  Result& operator=(const Result& o) {
    if (this != &o) {
      destroy();
      ok_ = o.ok_;
      if (ok_)
        new (&storage_.value) T(o.storage_.value);
      else
        new (&storage_.error) Error(o.storage_.error);
    }
    return *this;
  }
  Result& operator=(Result&& o) noexcept {
    if (this != &o) {
      destroy();
      ok_ = o.ok_;
      if (ok_)
        new (&storage_.value) T(std::move(o.storage_.value));
      else
        new (&storage_.error) Error(o.storage_.error);
    }
    return *this;
  }
  ~Result() { destroy(); }

  [[nodiscard]] constexpr bool ok() const noexcept { return ok_; }
  constexpr explicit operator bool() const noexcept { return ok_; }

  // Precondition: ok(). Checked in debug builds by the caller's tests, not at run time.
  [[nodiscard]] constexpr T& value() & noexcept { return storage_.value; }
  [[nodiscard]] constexpr const T& value() const& noexcept { return storage_.value; }
  [[nodiscard]] constexpr T&& value() && noexcept { return std::move(storage_.value); }
  constexpr T* operator->() noexcept { return &storage_.value; }
  constexpr const T* operator->() const noexcept { return &storage_.value; }
  constexpr T& operator*() noexcept { return storage_.value; }
  constexpr const T& operator*() const noexcept { return storage_.value; }

  // Precondition: !ok().
  [[nodiscard]] constexpr const Error& error() const noexcept { return storage_.error; }

  [[nodiscard]] constexpr T value_or(T fallback) const noexcept {
    return ok_ ? storage_.value : fallback;
  }

 private:
  constexpr void destroy() noexcept {
    if (ok_) storage_.value.~T();
  }
  union Storage {
    Storage() {}
    ~Storage() {}
    T value;
    Error error;
  } storage_;
  bool ok_;
};

// Status: success or an Error, for operations that return nothing.
class [[nodiscard]] Status {
 public:
  constexpr Status() noexcept = default;
  constexpr Status(Error error) noexcept : error_(error) {}
  [[nodiscard]] static constexpr Status ok_status() noexcept { return Status{}; }
  [[nodiscard]] constexpr bool ok() const noexcept { return error_.code == ErrorCode::kOk; }
  constexpr explicit operator bool() const noexcept { return ok(); }
  [[nodiscard]] constexpr const Error& error() const noexcept { return error_; }

 private:
  Error error_{};
};

}  // namespace ge::core
