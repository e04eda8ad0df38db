// A node's saves through the background saver (paper sections 4 and 5, the map memory and route
// kept from run to run; DESIGN.md sections 3 and 6): the part that WM2's map save and the BG2
// planner's route save share, so that the RCS handshake of a save lives in one place.
//
// CommandedSave is the save a command asks for (kSaveMap, kSaveRoute). It owns a saver slot and
// its last result, submits the node's payload in the command's cycle (or at each later cycle while
// the slot is still busy with the last save), and knows whether the current command waits on it:
// the node's state stays EXEC until a later cycle takes the thread's result, then DONE or ERROR,
// never in the command's own cycle however fast the disk. A new command ends that wait, but the
// save in flight is still counted when it finishes.
//
// PeriodicSave is a checkpoint: its own slot, file and period; a due checkpoint whose slot is still
// busy is skipped (the next period writes a newer one).
//
// The node keeps what differs: how it encodes its payload (a SaveEncoder), its file names, its
// error code and its counters, which it adds up from the SaveTally each call returns. Nothing
// after attach allocates. See docs/executive.md, "The background saver".
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/background_saver.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

// Writes a payload into a slot's buffer and returns its length; 0 when there is nothing to save
// (the slot is given back). A function and its owner instead of std::function: no allocation.
struct SaveEncoder {
  std::size_t (*encode)(void* owner, std::span<std::byte> buffer) = nullptr;
  void* owner = nullptr;

  std::size_t operator()(std::span<std::byte> buffer) const { return encode(owner, buffer); }
  // The encoder that calls owner->*Method(buffer), e.g. of<&Wm2Node::encode_save>(this).
  template <auto Method, typename Owner>
  static SaveEncoder of(Owner* owner) {
    return {[](void* o, std::span<std::byte> buffer) -> std::size_t {
              return (static_cast<Owner*>(o)->*Method)(buffer);
            },
            owner};
  }
};

// What one call did, for the node to add to its counters.
struct SaveTally {
  std::uint32_t written = 0;  // saves the thread wrote
  std::uint32_t failed = 0;   // saves the saver refused, or whose write failed
  std::uint32_t skipped = 0;  // checkpoints not taken: the last one was still being written
  // The save the current command waits on failed: the node sets its error code (execute() then
  // returns ERROR through take_state()).
  bool command_failed = false;
};

// How a refused submit is reported in a SavedResult.
SavedError saved_error_of(SaveSubmit refusal);

// The file a checkpoint of `file` goes to: file + ".checkpoint", or empty (no checkpoints) when
// `file` is empty or the result is longer than kSavedMaxPath.
std::string checkpoint_path_for(std::string_view file);

// What a commanded save and a checkpoint share: the saver, a slot of it, the file it writes and
// how its payload is encoded.
struct SaveTarget {
  BackgroundSaver* saver = nullptr;
  SaverSlot slot;
  std::string path;
  SavedKind kind = SavedKind::kMapMemory;
  std::uint16_t payload_version = 0;
  SaveEncoder encoder;

  // Start-up, before saver.start(): adds the slot. False (and nothing kept) when none is left.
  bool attach(BackgroundSaver& to, const char* slot_name, std::size_t capacity,
              std::string_view file, SavedKind file_kind, std::uint16_t version,
              SaveEncoder encode);
  bool attached() const { return saver != nullptr; }
  // Cycle path: the slot's buffer filled by the encoder, or empty when the slot is busy.
  // `length` 0 (nothing to save) gives the slot back.
  std::span<std::byte> claim_and_encode(std::size_t& length);
  SaveSubmit commit(std::size_t length);
  bool take_result(SavedResult& out) { return saver->take_result(slot, out); }
};

class CommandedSave {
 public:
  // Start-up, before saver.start(): a slot named `slot_name` of `capacity` bytes; files of `kind`
  // and `payload_version` written at `path` by `encoder`. False when the saver has no slot left.
  bool attach(BackgroundSaver& saver, const char* slot_name, std::size_t capacity,
              std::string_view path, SavedKind kind, std::uint16_t payload_version,
              SaveEncoder encoder) {
    return target_.attach(saver, slot_name, capacity, path, kind, payload_version, encoder);
  }
  bool attached() const { return target_.attached(); }

  // Cycle path, on every new command before it is handled: a save still in flight no longer
  // decides the node's state (it is still counted when it finishes).
  void new_command();
  // The save command (attached): submits now, or in later cycles while the slot is busy. The
  // command's state is EXEC until take_state() says otherwise.
  SaveTally command();
  // Every cycle, before execute(): takes the thread's result (never in the command's own cycle)
  // and submits a save that was waiting for its slot.
  SaveTally poll();
  // For execute() to return, once: DONE or ERROR when the command's save has ended, else EXEC.
  NodeState take_state();

  // Queued with the saver or waiting for its slot.
  bool in_flight() const { return queued_ || waiting_; }
  // Of the last save (once the thread has written it). A node that saves without a saver writes
  // its own result here too.
  const SavedResult& result() const { return result_; }
  SavedResult& result() { return result_; }

 private:
  // Claims, encodes and commits: false when the slot is busy (try again next cycle).
  bool submit(SaveTally& tally);

  SaveTarget target_;
  SavedResult result_;
  bool queued_ = false;                // the save is with the saver
  bool waiting_ = false;               // its slot was busy: submitted again next cycle
  bool reports_state_ = false;         // the current command is this save, still in flight
  bool queued_reports_state_ = false;  // the queued job is that save: its result ends it
  bool submitted_this_cycle_ = false;  // by the command in this cycle
  NodeState state_ = NodeState::kExec;
};

class PeriodicSave {
 public:
  // Start-up, before saver.start(): as CommandedSave, every `period_s` seconds; never when the
  // period is not positive or `path` is empty. False when the saver has no slot left.
  bool attach(BackgroundSaver& saver, const char* slot_name, std::size_t capacity,
              std::string_view path, SavedKind kind, std::uint16_t payload_version, double period_s,
              SaveEncoder encoder);
  bool attached() const { return target_.attached(); }

  // Cycle path. True when a checkpoint is due at `now`; the first call (enabled) only starts the
  // schedule, one period later.
  bool due(Nanos now);
  // Takes the due checkpoint: the next is one period after `now`; skipped when the slot is busy.
  SaveTally submit(Nanos now);
  // Every cycle: takes the thread's result.
  SaveTally poll();

  const SavedResult& result() const { return result_; }

 private:
  SaveTarget target_;
  bool enabled_ = false;
  Nanos period_ = 0;
  Nanos next_ = -1;
  SavedResult result_;
};

}  // namespace traverse::rcs
