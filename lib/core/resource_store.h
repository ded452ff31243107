// A typed set of owned resources, one object per type, made on first use and
// destroyed newest first. Session keeps the run's stage resources here (blur
// caches, OpenCL device slots, the Embree device) and ComputeDevice the
// buffers its kernels keep between calls, so the stage that needs a resource
// defines its type next to its code while the owner decides its lifetime:
// nothing is created behind a function-local static, and releasing the owner
// releases everything in an order that never outlives what it was built on.
#pragma once
#include <memory>
#include <mutex>
#include <typeindex>
#include <utility>
#include <vector>

namespace vf {

class ResourceStore {
 public:
  ResourceStore() = default;
  ResourceStore(const ResourceStore&) = delete;
  ResourceStore& operator=(const ResourceStore&) = delete;
  ~ResourceStore() { clear(); }

  // The store's T, default-constructed on the first call. T guards its own
  // state against concurrent users; the store only guards the lookup.
  template <class T>
  T& get() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [type, ptr] : items_)
      if (type == std::type_index(typeid(T))) return *static_cast<T*>(ptr.get());
    auto owned = std::make_shared<T>();
    T& ref = *owned;
    items_.emplace_back(std::type_index(typeid(T)), std::move(owned));
    return ref;
  }

  // Destroys every resource, newest first (a buffer before the device it
  // lives on, when the buffer was made later).
  void clear() {
    std::vector<std::pair<std::type_index, std::shared_ptr<void>>> items;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      items.swap(items_);
    }
    while (!items.empty()) items.pop_back();
  }

  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::type_index, std::shared_ptr<void>>> items_;
};

}  // namespace vf
