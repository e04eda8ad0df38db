// Shared-memory frames: ShmFrameWriter and ShmFrameSource in one process, over a real POSIX
// segment. Exact pixels (a pattern per frame number, odd sizes so an image ends inside a word),
// frame numbers and timestamps; kNone when nothing is new; skip-ahead for a slow reader; format
// and slot mismatches; a missing or foreign segment named in the error; a torn copy retried then
// dropped without touching the slot; kEnd after the writer closes; a writer thread racing the
// reader never shows a mixed frame; zero allocations in publish() and grab(), and in reopen() once
// opened (a reattach or a failed attempt), which refuses a new format. OpenCV-free.
#include "drivers/camera/shm_source.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "drivers/camera/shm_frame_writer.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::camera {
namespace {

constexpr ImageFormat kColour{7, 5, PixelFormat::kBgr8};  // 105 bytes: ends inside a word
constexpr ImageFormat kGrey{9, 3, PixelFormat::kGrey8};

std::string unique_name(const char* what) {
  static int counter = 0;
  return "/traverse-test-shmcam-" + std::to_string(::getpid()) + "-" + what + "-" +
         std::to_string(counter++);
}

std::uint8_t left_byte(std::uint64_t frame, std::size_t i) {
  return static_cast<std::uint8_t>(i * 3 + frame * 11 + 1);
}
std::uint8_t right_byte(std::uint64_t frame, std::size_t i) {
  return static_cast<std::uint8_t>(255 - left_byte(frame, i));
}

void fill(StereoFrame& pair, const ImageFormat& f, std::uint64_t frame) {
  for (std::size_t i = 0; i < f.bytes(); ++i) {
    pair.left.data[i] = left_byte(frame, i);
    pair.right.data[i] = right_byte(frame, i);
  }
  pair.timestamp = static_cast<rcs::Nanos>(1000 + 200 * frame);
}

// True when `pair` is exactly frame `frame`'s pattern (no test-assert inside: threads use it).
bool holds(const StereoFrame& pair, const ImageFormat& f, std::uint64_t frame) {
  for (std::size_t i = 0; i < f.bytes(); ++i) {
    if (pair.left.data[i] != left_byte(frame, i) || pair.right.data[i] != right_byte(frame, i))
      return false;
  }
  return true;
}

class ShmFrames : public ::testing::Test {
 protected:
  void open_both(const ImageFormat& format, std::uint32_t slots = kShmFrameDefaultSlots) {
    name_ = unique_name("eye");
    OpenError error;
    ASSERT_TRUE(writer_.open({name_, format, slots}, error)) << error.to_string();
    ASSERT_TRUE(input_.allocate(format, 1));
    source_ = std::make_unique<ShmFrameSource>(ShmSourceConfig{name_, format});
    ASSERT_TRUE(source_->open(error)) << error.to_string();
    ASSERT_TRUE(output_.allocate(source_->format(), 3));
  }

  void publish(std::uint64_t frame) {
    StereoFrame& pair = input_.slot(0);
    fill(pair, writer_.format(), frame);
    ASSERT_EQ(writer_.published(), frame);
    ASSERT_TRUE(writer_.publish(pair));
  }

  // The slot header of frame `frame`, through a mapping of our own (a "foreign process").
  ShmFrameSlotHeader* slot_of(std::uint64_t frame) {
    if (!poke_.valid()) {
      const rcs::ShmStatus status = rcs::ShmSegment::attach(name_, 0, poke_);
      EXPECT_TRUE(status.ok()) << status.message;
    }
    auto* base = static_cast<std::uint8_t*>(poke_.data());
    const auto* header = static_cast<ShmFrameHeader*>(poke_.data());
    return reinterpret_cast<ShmFrameSlotHeader*>(
        base + shm_frame_header_bytes() + (frame % header->slot_count) * header->slot_stride);
  }

  std::string name_;
  ShmFrameWriter writer_;
  FrameRing input_;
  FrameRing output_;
  std::unique_ptr<ShmFrameSource> source_;
  rcs::ShmSegment poke_;
};

TEST_F(ShmFrames, DeliversExactPixelsFrameNumbersAndTimestamps) {
  open_both(kColour);
  EXPECT_EQ(source_->format(), kColour);
  EXPECT_EQ(source_->writer_pid(), ::getpid());
  StereoFrame& out = output_.next();
  EXPECT_EQ(source_->grab(out).status, GrabStatus::kNone);  // nothing published yet
  publish(0);
  GrabResult r = source_->grab(out);
  ASSERT_EQ(r.status, GrabStatus::kFrame) << to_string(r.error);
  EXPECT_TRUE(holds(out, kColour, 0));
  EXPECT_EQ(out.sequence, 0u);
  EXPECT_EQ(out.timestamp, 1000);
  EXPECT_EQ(source_->grab(output_.next()).status, GrabStatus::kNone);  // the same frame again
  for (std::uint64_t k = 1; k < 10; ++k) {
    publish(k);
    StereoFrame& next = output_.next();
    ASSERT_EQ(source_->grab(next).status, GrabStatus::kFrame);
    EXPECT_TRUE(holds(next, kColour, k)) << "frame " << k;
    EXPECT_EQ(next.sequence, k);
    EXPECT_EQ(next.timestamp, static_cast<rcs::Nanos>(1000 + 200 * k));
    EXPECT_EQ(source_->grab(next).status, GrabStatus::kNone);
  }
  EXPECT_EQ(source_->counters().frames, 10u);
  EXPECT_EQ(source_->counters().dropped, 0u);
  EXPECT_EQ(source_->skipped(), 0u);
  EXPECT_EQ(source_->writer_published(), 10u);
  // A pattern that does not hold a different frame: the check itself can fail.
  EXPECT_FALSE(holds(out, kColour, 1));
}

TEST_F(ShmFrames, GreyFramesToo) {
  open_both(kGrey, 2);
  publish(0);
  publish(1);
  publish(2);
  StereoFrame& out = output_.next();
  ASSERT_EQ(source_->grab(out).status, GrabStatus::kFrame);
  EXPECT_EQ(out.sequence, 2u);
  EXPECT_TRUE(holds(out, kGrey, 2));
}

TEST_F(ShmFrames, ASlowReaderSkipsToTheNewestAndCountsWhatItMissed) {
  open_both(kColour);  // 4 slots
  for (std::uint64_t k = 0; k < 10; ++k)
    publish(k);
  StereoFrame& out = output_.next();
  ASSERT_EQ(source_->grab(out).status, GrabStatus::kFrame);
  EXPECT_EQ(out.sequence, 9u);
  EXPECT_TRUE(holds(out, kColour, 9));
  EXPECT_EQ(out.timestamp, 1000 + 200 * 9);
  EXPECT_EQ(source_->skipped(), 9u);
  publish(10);
  publish(11);
  StereoFrame& later = output_.next();
  ASSERT_EQ(source_->grab(later).status, GrabStatus::kFrame);
  EXPECT_EQ(later.sequence, 11u);
  EXPECT_EQ(source_->skipped(), 10u);
  EXPECT_EQ(source_->counters().frames, 2u);
  EXPECT_EQ(source_->counters().dropped, 0u);  // skipping is not dropping
}

TEST_F(ShmFrames, AReaderThatAttachesLateStartsAtTheNewestFrame) {
  open_both(kColour);
  for (std::uint64_t k = 0; k < 5; ++k)
    publish(k);
  ShmFrameSource late(ShmSourceConfig{name_, {}});  // width 0: takes the writer's format
  OpenError error;
  ASSERT_TRUE(late.open(error)) << error.to_string();
  EXPECT_EQ(late.format(), kColour);
  StereoFrame& out = output_.next();
  ASSERT_EQ(late.grab(out).status, GrabStatus::kFrame);
  EXPECT_EQ(out.sequence, 4u);
  EXPECT_EQ(late.skipped(), 0u);
  EXPECT_EQ(late.grab(out).status, GrabStatus::kNone);
}

TEST_F(ShmFrames, AFormatMismatchIsRefusedAtOpenAndASlotMismatchAtGrab) {
  open_both(kColour);
  ShmFrameSource wrong(ShmSourceConfig{name_, kGrey});
  OpenError error;
  EXPECT_FALSE(wrong.open(error));
  EXPECT_EQ(error.source, name_);
  EXPECT_NE(error.reason.find("carries 7x5 bgr8 frames, expected 9x3 grey8"), std::string::npos)
      << error.to_string();
  EXPECT_EQ(wrong.grab(output_.next()).error, GrabError::kNotOpen);

  publish(0);
  FrameRing other;
  ASSERT_TRUE(other.allocate(kGrey, 1));
  const GrabResult r = source_->grab(other.next());
  EXPECT_EQ(r.status, GrabStatus::kError);
  EXPECT_EQ(r.error, GrabError::kSlotMismatch);
  EXPECT_EQ(source_->counters().dropped, 0u);  // the caller's mistake, not a dropped pair
  // The frame is still there for a proper slot.
  ASSERT_EQ(source_->grab(output_.next()).status, GrabStatus::kFrame);

  // The writer refuses a frame of another format, and publishes nothing.
  EXPECT_FALSE(writer_.publish(other.slot(0)));
  EXPECT_EQ(writer_.published(), 1u);
}

TEST_F(ShmFrames, AHeaderChangedUnderTheReaderIsASizeMismatch) {
  open_both(kColour);
  publish(0);
  slot_of(0);  // maps the segment
  auto* header = static_cast<ShmFrameHeader*>(poke_.data());
  header->width = 8;
  const GrabResult r = source_->grab(output_.next());
  EXPECT_EQ(r.status, GrabStatus::kError);
  EXPECT_EQ(r.error, GrabError::kSizeMismatch);
  EXPECT_EQ(source_->counters().size_errors, 1u);
  EXPECT_EQ(source_->counters().dropped, 1u);
  header->width = kColour.width;
  EXPECT_EQ(source_->grab(output_.next()).status, GrabStatus::kFrame);
}

// The capture thread's reconnect path after start-up (traverse-sim restarting): reopen() reuses
// the staging pair and formats its reasons in fixed buffers, so neither a reattach nor a failed
// attempt while the segment is gone allocates; a writer that comes back with another format is
// refused, since the consumer's buffers are sized. The writers are created between the measured
// stretches (creating a segment allocates; that is the writer's start-up).
TEST_F(ShmFrames, ReopenAfterTheFirstOpenAllocatesNothingAndRefusesANewFormat) {
  ASSERT_TRUE(test::allocation_counting_active());
  open_both(kColour);
  ShmFrameSource any(ShmSourceConfig{name_, {}});  // width 0: the first open fixes the format
  OpenError open_error;
  ASSERT_TRUE(any.open(open_error)) << open_error.to_string();
  ReopenError error;
  std::uint64_t allocations = 0;
  {
    test::AllocationGuard guard;
    for (std::uint64_t k = 0; k < 20; ++k) {
      source_->close();
      EXPECT_EQ(source_->grab(output_.slot(0)).error, GrabError::kNotOpen);
      ASSERT_TRUE(source_->reopen(error)) << error.text;
      publish(k);
      ASSERT_EQ(source_->grab(output_.slot(0)).status, GrabStatus::kFrame) << k;
      EXPECT_TRUE(holds(output_.slot(0), kColour, k));
    }
    allocations += guard.count();
  }
  writer_.close();  // the simulator stops: the name is gone
  {
    test::AllocationGuard guard;
    for (int k = 0; k < 20; ++k) {
      EXPECT_FALSE(source_->reopen(error));
      EXPECT_FALSE(any.reopen(error));
    }
    allocations += guard.count();
  }
  const std::string text = error.text;
  EXPECT_EQ(text.rfind(name_ + ": shared memory '" + name_ + "': cannot attach: No such file", 0),
            0u)
      << text;
  EXPECT_NE(text.find("is its writer running?"), std::string::npos) << text;
  EXPECT_EQ(source_->grab(output_.slot(0)).error, GrabError::kNotOpen);

  ASSERT_TRUE(writer_.open({name_, kColour, 4}, open_error)) << open_error.to_string();
  {
    test::AllocationGuard guard;
    ASSERT_TRUE(source_->reopen(error)) << error.text;
    ASSERT_TRUE(any.reopen(error)) << error.text;
    publish(0);
    EXPECT_EQ(source_->grab(output_.slot(0)).status, GrabStatus::kFrame);
    EXPECT_EQ(any.grab(output_.slot(1)).status, GrabStatus::kFrame);
    EXPECT_TRUE(holds(output_.slot(1), kColour, 0));
    allocations += guard.count();
  }
  EXPECT_EQ(allocations, 0u);

  // Back with another image size: refused by both, in words that say why.
  any.close();
  source_->close();
  writer_.close();
  ASSERT_TRUE(writer_.open({name_, kGrey, 4}, open_error)) << open_error.to_string();
  {
    test::AllocationGuard guard;
    EXPECT_FALSE(any.reopen(error));
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_NE(std::string(error.text).find("carries 9x3 grey8 frames now, but 7x5 bgr8 before"),
            std::string::npos)
      << error.text;
  EXPECT_FALSE(source_->reopen(error));
  EXPECT_NE(std::string(error.text).find("carries 9x3 grey8 frames, expected 7x5 bgr8"),
            std::string::npos)
      << error.text;
  EXPECT_EQ(any.grab(output_.slot(0)).error, GrabError::kNotOpen);
  // A full open() is start-up: it takes the new size.
  ASSERT_TRUE(any.open(open_error)) << open_error.to_string();
  EXPECT_EQ(any.format(), kGrey);
}

// Before any successful open, reopen() is the first open: it takes the staging then.
TEST(ShmFrameSource, ReopenBeforeAnyOpenIsTheFirstOpen) {
  const std::string name = unique_name("late");
  ShmFrameSource source(ShmSourceConfig{name, kGrey});
  ReopenError error;
  EXPECT_FALSE(source.reopen(error));
  EXPECT_EQ(std::string(error.text).rfind(name + ": shared memory", 0), 0u) << error.text;
  ShmFrameWriter writer;
  OpenError open_error;
  ASSERT_TRUE(writer.open({name, kGrey, 2}, open_error)) << open_error.to_string();
  ASSERT_TRUE(source.reopen(error)) << error.text;
  EXPECT_EQ(source.format(), kGrey);
}

TEST(ShmFrameSource, AMissingSegmentIsNamedInTheError) {
  const std::string name = unique_name("missing");
  ShmFrameSource source(ShmSourceConfig{name, kColour});
  OpenError error;
  EXPECT_FALSE(source.open(error));
  EXPECT_EQ(error.source, name);
  const std::string text = error.to_string();
  EXPECT_EQ(text.rfind(name + ": ", 0), 0u) << text;
  EXPECT_NE(text.find("No such file or directory"), std::string::npos) << text;
  EXPECT_NE(text.find("is its writer running?"), std::string::npos) << text;
  FrameRing ring;
  ASSERT_TRUE(ring.allocate(kColour, 1));
  EXPECT_EQ(source.grab(ring.next()).error, GrabError::kNotOpen);
}

TEST(ShmFrameSource, ASegmentThatIsNotAFrameSegmentIsRefused) {
  const std::string name = unique_name("foreign");
  rcs::ShmSegment foreign;
  ASSERT_TRUE(rcs::ShmSegment::create(name, 4096, rcs::ShmCreateMode::kExclusive, foreign).ok());
  std::memset(foreign.data(), 0x5A, 4096);
  ShmFrameSource source(ShmSourceConfig{name, {}});
  OpenError error;
  EXPECT_FALSE(source.open(error));
  EXPECT_NE(error.reason.find("not a frame segment (magic 0x5a5a5a5a)"), std::string::npos)
      << error.to_string();
  // A frame segment of another layout version.
  std::memset(foreign.data(), 0, 4096);
  auto* header = static_cast<ShmFrameHeader*>(foreign.data());
  header->layout_version = kShmFrameLayoutVersion + 1;
  header->magic.store(kShmFrameMagic);
  EXPECT_FALSE(source.open(error));
  EXPECT_NE(error.reason.find("layout version 2, this program reads version 1"), std::string::npos)
      << error.to_string();
  // Right version, but the header's sizes do not match the mapping.
  header->layout_version = kShmFrameLayoutVersion;
  header->width = kColour.width;
  header->height = kColour.height;
  header->pixel_format = static_cast<std::uint8_t>(PixelFormat::kBgr8);
  header->slot_count = 4;
  EXPECT_FALSE(source.open(error));
  EXPECT_NE(error.reason.find("inconsistent frame header"), std::string::npos) << error.to_string();
}

TEST_F(ShmFrames, ATornCopyIsRetriedThenDroppedWithoutTouchingTheSlot) {
  open_both(kColour);
  publish(0);
  publish(1);
  // The newest slot odd: what a reader sees when the writer laps it during the copy (or a
  // writer died inside that slot).
  ShmFrameSlotHeader* slot = slot_of(1);
  const std::uint64_t sequence = slot->sequence.load();
  slot->sequence.store(sequence + 1);
  StereoFrame& out = output_.next();
  std::memset(out.left.data, 0xAB, kColour.bytes());
  std::memset(out.right.data, 0xAB, kColour.bytes());
  const GrabResult r = source_->grab(out);
  EXPECT_EQ(r.status, GrabStatus::kError);
  EXPECT_EQ(r.error, GrabError::kRead);
  EXPECT_EQ(source_->torn_reads(), static_cast<std::uint64_t>(kShmReadAttempts));
  EXPECT_EQ(source_->counters().dropped, 1u);
  EXPECT_EQ(source_->counters().read_errors, 1u);
  for (std::size_t i = 0; i < kColour.bytes(); ++i)
    ASSERT_EQ(out.left.data[i], 0xAB) << i;
  // A slot that holds another frame than the one `published` points at is torn too.
  slot->sequence.store(sequence);
  slot->frame.store(5);
  EXPECT_EQ(source_->grab(out).error, GrabError::kRead);
  EXPECT_EQ(source_->counters().dropped, 2u);
  // Whole again: the next grab delivers it.
  slot->frame.store(1);
  ASSERT_EQ(source_->grab(out).status, GrabStatus::kFrame);
  EXPECT_EQ(out.sequence, 1u);
  EXPECT_TRUE(holds(out, kColour, 1));
}

TEST_F(ShmFrames, AfterTheWriterClosesTheLastFrameIsReadThenEnd) {
  open_both(kColour);
  publish(0);
  writer_.close();
  EXPECT_TRUE(source_->writer_closed());
  StereoFrame& out = output_.next();
  ASSERT_EQ(source_->grab(out).status, GrabStatus::kFrame);  // its mapping outlives the name
  EXPECT_TRUE(holds(out, kColour, 0));
  EXPECT_EQ(source_->grab(out).status, GrabStatus::kEnd);
  // The name is gone: a new reader is told nobody writes it.
  ShmFrameSource again(ShmSourceConfig{name_, kColour});
  OpenError error;
  EXPECT_FALSE(again.open(error));
  EXPECT_EQ(error.source, name_);
}

TEST_F(ShmFrames, ASecondWriterOfALiveSegmentIsRefused) {
  open_both(kColour);
  ShmFrameWriter second;
  OpenError error;
  EXPECT_FALSE(second.open({name_, kColour, 4}, error));
  EXPECT_EQ(error.source, name_);
  EXPECT_NE(error.reason.find("in use by a running process"), std::string::npos)
      << error.to_string();
  EXPECT_FALSE(second.open({unique_name("bad"), kColour, 1}, error));  // under two slots
  EXPECT_NE(error.reason.find("1 slots (2 to 64)"), std::string::npos) << error.to_string();
}

// The seqlock under a real race: a writer thread publishes as fast as it can into two slots
// (the most laps) while the reader grabs; every delivered pair is one frame's pattern, whole.
TEST_F(ShmFrames, AWriterThreadRacingTheReaderNeverShowsAMixedFrame) {
  const ImageFormat big{64, 48, PixelFormat::kBgr8};
  open_both(big, 2);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    FrameRing ring;
    ring.allocate(big, 1);
    for (std::uint64_t k = 0; !stop.load(); ++k) {
      fill(ring.slot(0), big, k);
      writer_.publish(ring.slot(0));
    }
  });
  int frames = 0;
  int bad = 0;
  std::uint64_t last = 0;
  bool ordered = true;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (frames < 1000 && std::chrono::steady_clock::now() < end) {
    StereoFrame& out = output_.next();
    if (source_->grab(out).status != GrabStatus::kFrame)
      continue;
    if (frames > 0 && out.sequence <= last)
      ordered = false;
    last = out.sequence;
    ++frames;
    if (!holds(out, big, out.sequence) ||
        out.timestamp != static_cast<rcs::Nanos>(1000 + 200 * out.sequence))
      ++bad;
  }
  stop.store(true);
  writer.join();
  EXPECT_GT(frames, 10);
  EXPECT_EQ(bad, 0);
  EXPECT_TRUE(ordered);
  EXPECT_EQ(source_->counters().frames, static_cast<std::uint64_t>(frames));
  std::printf("race: %d frames, %llu torn copies retried, %llu dropped, %llu skipped\n", frames,
              static_cast<unsigned long long>(source_->torn_reads()),
              static_cast<unsigned long long>(source_->counters().dropped),
              static_cast<unsigned long long>(source_->skipped()));
}

TEST_F(ShmFrames, PublishAndGrabDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());
  open_both(kColour);
  std::uint64_t k = 0;
  int frames = 0;
  const auto allocations = test::allocations_in_steady_state(3, 50, [&] {
    writer_.publish(input_.slot(0));
    ++k;
    frames += source_->grab(output_.next()).status == GrabStatus::kFrame;
    frames += source_->grab(output_.next()).status == GrabStatus::kFrame;  // kNone
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(k, 53u);
  EXPECT_EQ(frames, 53);
  EXPECT_EQ(writer_.published(), 53u);
}

}  // namespace
}  // namespace traverse::drivers::camera
