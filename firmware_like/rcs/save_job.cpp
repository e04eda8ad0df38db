#include "firmware_like/rcs/save_job.hpp"

namespace traverse::rcs {

SavedError saved_error_of(SaveSubmit refusal) {
  switch (refusal) {
    case SaveSubmit::kQueued:
      return SavedError::kNone;
    case SaveSubmit::kPathTooLong:
      return SavedError::kPathTooLong;
    case SaveSubmit::kBusy:
    case SaveSubmit::kTooLarge:
    case SaveSubmit::kNoSlot:
      break;
  }
  return SavedError::kWriteFailed;
}

std::string checkpoint_path_for(std::string_view file) {
  constexpr std::string_view kSuffix = ".checkpoint";
  if (file.empty() || file.size() + kSuffix.size() > kSavedMaxPath)
    return {};
  std::string path(file);
  path += kSuffix;
  return path;
}

bool SaveTarget::attach(BackgroundSaver& to, const char* slot_name, std::size_t capacity,
                        std::string_view file, SavedKind file_kind, std::uint16_t version,
                        SaveEncoder encode) {
  const SaverSlot added = to.add_slot(slot_name, capacity);
  if (!added.valid())
    return false;
  saver = &to;
  slot = added;
  path = file;
  kind = file_kind;
  payload_version = version;
  encoder = encode;
  return true;
}

std::span<std::byte> SaveTarget::claim_and_encode(std::size_t& length) {
  length = 0;
  const std::span<std::byte> buffer = saver->claim(slot);
  if (buffer.empty())
    return buffer;
  length = encoder(buffer);
  if (length == 0)
    saver->release(slot);
  return buffer;
}

SaveSubmit SaveTarget::commit(std::size_t length) {
  return saver->commit(slot, path, kind, payload_version, length);
}

void CommandedSave::new_command() {
  reports_state_ = false;
  queued_reports_state_ = false;
  state_ = NodeState::kExec;
}

SaveTally CommandedSave::command() {
  SaveTally tally;
  if (!target_.attached())
    return tally;
  // EXEC until the thread has written it: DONE or ERROR in the cycle that takes the result.
  reports_state_ = true;
  submitted_this_cycle_ = true;
  waiting_ = !submit(tally);
  return tally;
}

bool CommandedSave::submit(SaveTally& tally) {
  std::size_t length = 0;
  if (target_.claim_and_encode(length).empty())
    return false;  // the last save is still being written: again next cycle
  const char* path = target_.path.c_str();
  queued_ = false;
  if (length == 0) {
    result_.fail(SavedError::kWriteFailed, "%s: save refused: nothing to save", path);
  } else {
    const SaveSubmit r = target_.commit(length);
    queued_ = r == SaveSubmit::kQueued;
    if (!queued_)
      result_.fail(saved_error_of(r), "%s: save refused: %s", path, to_string(r));
  }
  queued_reports_state_ = queued_ && reports_state_;
  if (!queued_) {  // fails as a write would
    ++tally.failed;
    if (reports_state_) {
      tally.command_failed = true;
      state_ = NodeState::kError;
    }
  }
  return true;
}

SaveTally CommandedSave::poll() {
  SaveTally tally;
  if (!target_.attached())
    return tally;
  // Never in the command's own cycle: DONE or ERROR comes in a later one, however fast the disk.
  const bool just_submitted = submitted_this_cycle_;
  submitted_this_cycle_ = false;
  if (!just_submitted && target_.take_result(result_)) {
    queued_ = false;
    ++(result_.ok() ? tally.written : tally.failed);
    if (queued_reports_state_) {
      tally.command_failed = !result_.ok();
      state_ = result_.ok() ? NodeState::kDone : NodeState::kError;
      reports_state_ = false;
      queued_reports_state_ = false;
    }
  }
  if (waiting_)
    waiting_ = !submit(tally);
  return tally;
}

NodeState CommandedSave::take_state() {
  const NodeState state = state_;
  state_ = NodeState::kExec;
  return state;
}

bool PeriodicSave::attach(BackgroundSaver& saver, const char* slot_name, std::size_t capacity,
                          std::string_view path, SavedKind kind, std::uint16_t payload_version,
                          double period_s, SaveEncoder encoder) {
  if (!target_.attach(saver, slot_name, capacity, path, kind, payload_version, encoder))
    return false;
  enabled_ = period_s > 0.0 && !path.empty();
  period_ = static_cast<Nanos>(period_s * kNanosPerSecond);
  return true;
}

bool PeriodicSave::due(Nanos now) {
  if (!target_.attached() || !enabled_)
    return false;
  if (next_ < 0)
    next_ = now + period_;
  return now >= next_;
}

SaveTally PeriodicSave::submit(Nanos now) {
  SaveTally tally;
  if (!target_.attached() || !enabled_)
    return tally;
  next_ = now + period_;
  std::size_t length = 0;
  if (target_.claim_and_encode(length).empty())
    ++tally.skipped;
  else if (length > 0 && target_.commit(length) != SaveSubmit::kQueued)
    ++tally.failed;
  return tally;
}

SaveTally PeriodicSave::poll() {
  SaveTally tally;
  if (target_.attached() && target_.take_result(result_))
    ++(result_.ok() ? tally.written : tally.failed);
  return tally;
}

}  // namespace traverse::rcs
