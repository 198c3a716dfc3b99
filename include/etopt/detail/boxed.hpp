// etopt/detail/boxed.hpp - a heap-allocated value with value semantics (deep copy), to keep
// large, rarely touched members (steppers) out of the hot part of an object.
#pragma once

#include <memory>
#include <utility>

namespace etopt::detail {

template <class T>
class Boxed {
 public:
  Boxed() = default;
  Boxed(const Boxed& other) : ptr_(other.ptr_ ? std::make_unique<T>(*other.ptr_) : nullptr) {}
  Boxed(Boxed&&) noexcept = default;
  Boxed& operator=(const Boxed& other) {
    if (this != &other) ptr_ = other.ptr_ ? std::make_unique<T>(*other.ptr_) : nullptr;
    return *this;
  }
  Boxed& operator=(Boxed&&) noexcept = default;
  ~Boxed() = default;

  template <class... Args>
  T& emplace(Args&&... args) {
    ptr_ = std::make_unique<T>(std::forward<Args>(args)...);
    return *ptr_;
  }
  void reset() noexcept { ptr_.reset(); }
  explicit operator bool() const noexcept { return static_cast<bool>(ptr_); }
  T& operator*() noexcept { return *ptr_; }
  const T& operator*() const noexcept { return *ptr_; }
  T* operator->() noexcept { return ptr_.get(); }
  const T* operator->() const noexcept { return ptr_.get(); }

 private:
  std::unique_ptr<T> ptr_;
};

}  // namespace etopt::detail
