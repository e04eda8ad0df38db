// Channel write+read against the obvious peer, a std::mutex-protected buffer copied with memcpy,
// for 64 B, 40 KB and 600 KB messages, in-process and in shared memory (DESIGN.md sections 4 and
// 10). The ratios come from this process's own measurements, printed after the runs.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <vector>

#include "bench/best_time_reporter.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/shm_segment.hpp"

namespace traverse::rcs {
namespace {

template <std::size_t kSize>
struct Blob {
  static constexpr std::uint16_t kTypeId = 9300;
  static constexpr const char* kTypeName = "BenchBlob";
  std::array<std::byte, kSize> bytes;
};

struct AlignedDelete {
  void operator()(std::byte* p) const { ::operator delete[](p, std::align_val_t{64}); }
};

// Latest mode, two slots: the usual shape of a big sensor channel. One write, one read per
// iteration, both in this thread, so the figure is the cost of the two copies plus the protocol.
template <std::size_t kSize>
void run_channel(benchmark::State& state, ChannelCore& core) {
  using T = Blob<kSize>;
  ChannelWriter<T> writer(core);
  ChannelReader<T> reader(core);
  auto in = std::make_unique<T>();
  auto out = std::make_unique<T>();
  std::memset(in.get(), 1, sizeof(T));
  for (auto _ : state) {
    in->bytes[0] = static_cast<std::byte>(state.iterations());
    writer.write(*in);
    const ReadResult r = reader.read(*out);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(out->bytes[kSize - 1]);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 *
                          static_cast<std::int64_t>(kSize));
}

template <std::size_t kSize>
void bm_channel_local(benchmark::State& state) {
  const std::size_t bytes = ChannelCore::bytes_for(kSize, 2);
  std::unique_ptr<std::byte, AlignedDelete> memory(
      static_cast<std::byte*>(::operator new[](bytes, std::align_val_t{64})));
  ChannelCore core = ChannelCore::format(memory.get(), bytes, type_info_of<Blob<kSize>>(),
                                         ChannelMode::kLatest, 2);
  run_channel<kSize>(state, core);
}

template <std::size_t kSize>
void bm_channel_shm(benchmark::State& state) {
  const std::size_t bytes = ChannelCore::bytes_for(kSize, 2);
  const std::string name = "/traverse.channel_bench." + std::to_string(getpid());
  ShmSegment segment;
  const ShmStatus status = ShmSegment::create(name, bytes, ShmCreateMode::kReplaceStale, segment);
  if (!status.ok()) {
    state.SkipWithError(status.message.c_str());
    return;
  }
  ChannelCore core = ChannelCore::format(segment.data(), segment.size(),
                                         type_info_of<Blob<kSize>>(), ChannelMode::kLatest, 2);
  run_channel<kSize>(state, core);
}

// The peer: one buffer under a mutex, copied in and out with memcpy.
template <std::size_t kSize>
void bm_mutex_memcpy(benchmark::State& state) {
  using T = Blob<kSize>;
  std::mutex mutex;
  auto buffer = std::make_unique<T>();
  auto in = std::make_unique<T>();
  auto out = std::make_unique<T>();
  std::memset(in.get(), 1, sizeof(T));
  for (auto _ : state) {
    in->bytes[0] = static_cast<std::byte>(state.iterations());
    {
      std::lock_guard<std::mutex> lock(mutex);
      std::memcpy(buffer.get(), in.get(), sizeof(T));
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      std::memcpy(out.get(), buffer.get(), sizeof(T));
    }
    benchmark::DoNotOptimize(out->bytes[kSize - 1]);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 *
                          static_cast<std::int64_t>(kSize));
}

template <std::size_t kSize>
void register_size(const char* label) {
  benchmark::RegisterBenchmark((std::string("channel_local/") + label).c_str(),
                               bm_channel_local<kSize>);
  benchmark::RegisterBenchmark((std::string("channel_shm/") + label).c_str(),
                               bm_channel_shm<kSize>);
  benchmark::RegisterBenchmark((std::string("mutex_memcpy/") + label).c_str(),
                               bm_mutex_memcpy<kSize>);
}

}  // namespace
}  // namespace traverse::rcs

int main(int argc, char** argv) {
  using traverse::rcs::register_size;
  register_size<64>("64B");
  register_size<40 * 1024>("40KB");
  register_size<600 * 1024>("600KB");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  traverse::bench::BestTimeReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  // The console reporter may leave a colour reset without a newline; start the ratios clean.
  std::fflush(stdout);
  std::printf("\n");
  const auto& best = reporter.best();
  for (const char* size : {"64B", "40KB", "600KB"}) {
    const auto peer = best.find(std::string("mutex_memcpy/") + size);
    if (peer == best.end() || peer->second <= 0)
      continue;
    for (const char* storage : {"local", "shm"}) {
      const auto ours = best.find(std::string("channel_") + storage + "/" + size);
      if (ours == best.end())
        continue;
      std::printf("ratio channel_%s_%s = %.2f (ours/peer, lower is better)\n", size, storage,
                  ours->second / peer->second);
    }
  }
  return 0;
}
