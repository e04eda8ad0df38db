// Test helper: an in-process channel with its own storage, for tests that only need a wire
// between two objects.
#pragma once

#include <cstddef>
#include <memory>

#include "firmware_like/rcs/channel.hpp"

namespace traverse::test {

template <rcs::Message T>
class LocalChannel {
 public:
  explicit LocalChannel(rcs::ChannelMode mode = rcs::ChannelMode::kLatest, std::uint32_t slots = 2)
      : bytes_(rcs::ChannelCore::bytes_for(sizeof(T), slots)),
        memory_(static_cast<std::byte*>(::operator new (bytes_, std::align_val_t{64}))) {
    core_ = rcs::ChannelCore::format(memory_.get(), bytes_, rcs::type_info_of<T>(), mode, slots);
  }
  rcs::ChannelWriter<T> writer() { return rcs::ChannelWriter<T>(core_); }
  rcs::ChannelReader<T> reader() { return rcs::ChannelReader<T>(core_); }
  rcs::ChannelCore& core() { return core_; }

 private:
  struct AlignedDelete {
    void operator()(std::byte* p) const { ::operator delete (p, std::align_val_t{64}); }
  };
  std::size_t bytes_;
  std::unique_ptr<std::byte, AlignedDelete> memory_;
  rcs::ChannelCore core_;
};

}  // namespace traverse::test
