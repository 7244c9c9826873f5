#pragma once
// An owning pointer to a polymorphic object that copies by the object's
// clone() (HumanPolicy, ReplanPolicy): a class holding one keeps its copy
// constructor defaulted, so a member added to it is copied without anyone
// having to remember to. Internal (hrc::detail).

#include <memory>
#include <utility>

namespace hrc::detail {

template <class T>
class ClonePtr {
public:
    ClonePtr() = default;
    explicit ClonePtr(std::unique_ptr<T> p) : p_(std::move(p)) {}
    ClonePtr(const ClonePtr& o) : p_(o.p_ ? o.p_->clone() : nullptr) {}
    ClonePtr& operator=(const ClonePtr& o) {
        if (this != &o) p_ = o.p_ ? o.p_->clone() : nullptr;
        return *this;
    }
    ClonePtr(ClonePtr&&) noexcept = default;
    ClonePtr& operator=(ClonePtr&&) noexcept = default;
    ~ClonePtr() = default;

    T* get() const { return p_.get(); }
    T& operator*() const { return *p_; }
    T* operator->() const { return p_.get(); }
    explicit operator bool() const { return p_ != nullptr; }

private:
    std::unique_ptr<T> p_;
};

}  // namespace hrc::detail
