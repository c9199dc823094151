#pragma once
// The audio track: the walker has one pair of ears, so speech, tones and earcons take turns.
// Plain logic over a clock that the caller passes in (tests use a fake one):
//   - urgent sounds (faults, obstacle and glass warnings) interrupt a normal sound in progress and
//     go before every queued normal sound; among themselves they keep their order;
//   - a new sound of a function replaces a queued, not yet started sound of the same function
//     (the newer decision wins); an urgent one also cuts its own kind in progress (a newer
//     command's answer, a closer obstacle);
//   - a sound that has not started by its deadline (its decision time plus its cycle) is dropped,
//     never said late;
//   - held (the wearer holds the push-to-talk button to speak), every sound but the warnings
//     waits and one in progress is cut (a sentence, the answer to a command), so that the
//     wearer's words are heard; warnings play as ever (one is never held back for a command).
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace t4t {

struct TrackItem {
  int id = 0;
  std::string key;         // what "the same function" means for replacement: "transparency", "fault:camera_lost"
  bool urgent = false;
  bool warning = false;    // obstacle, glass, fault: never held back (hold)
  double decided_t = 0;    // when it was decided
  double deadline_t = 0;   // not started by then: dropped
  double duration_s = 0;   // how long it plays
};

struct TrackEvent {
  enum Kind { started, finished, interrupted, dropped, replaced } kind = started;
  int id = 0;
  double t = 0;            // when it happened on the track's clock
  bool by_hold = false;    // interrupted: by the hold (the talk button), not by an urgent sound
};
const char* track_event_name(TrackEvent::Kind k);

class AudioTrack {
 public:
  // Adds a sound decided at `now` (after advancing to now). Returns what happened, in order.
  std::vector<TrackEvent> submit(const TrackItem& item, double now);
  // Moves the clock to `now`: finishes what has played out, starts the next, drops the expired.
  std::vector<TrackEvent> advance(double now);
  // Holds normal sounds back from `now` (held) or lets them play again (not held).
  std::vector<TrackEvent> hold(bool held, double now);
  bool held() const { return held_; }
  // Plays everything queued to its end (for the end of a recording; it ends a hold); returns the
  // events and sets `end` to when the track falls silent.
  std::vector<TrackEvent> drain(double now, double* end = nullptr);
  std::optional<TrackItem> playing() const { return playing_; }
  double playing_since() const { return playing_start_; }
  size_t queued() const { return queue_.size(); }
  bool idle() const { return !playing_ && queue_.empty(); }

 private:
  void start_next(double at, double now, std::vector<TrackEvent>& out);

  std::optional<TrackItem> playing_;
  double playing_start_ = 0;
  std::deque<TrackItem> queue_;
  bool held_ = false;
};

}  // namespace t4t
