// The audio track's order: priority, replacement and deadlines (see t4t/assist/scheduler.h).
#include "t4t/assist/scheduler.h"

#include <algorithm>

namespace t4t {

const char* track_event_name(TrackEvent::Kind k) {
  switch (k) {
    case TrackEvent::started: return "started";
    case TrackEvent::finished: return "finished";
    case TrackEvent::interrupted: return "interrupted";
    case TrackEvent::dropped: return "dropped";
    case TrackEvent::replaced: return "replaced";
  }
  return "started";
}

// Starts the first queued sound that is still in time at `at` (dropping those that are not); held,
// the first warning (the rest wait for the release).
void AudioTrack::start_next(double at, double now, std::vector<TrackEvent>& out) {
  while (!queue_.empty()) {
    auto it = held_ ? std::find_if(queue_.begin(), queue_.end(), [](const TrackItem& q) { return q.warning; })
                    : queue_.begin();
    if (it == queue_.end()) return;
    const TrackItem next = *it;
    const double start = std::max(at, next.decided_t);
    if (start > next.deadline_t + 1e-9) {
      out.push_back({TrackEvent::dropped, next.id, start});
      queue_.erase(it);
      continue;
    }
    if (start > now) return;  // decided in the future of this clock: wait for it
    queue_.erase(it);
    playing_ = next;
    playing_start_ = start;
    out.push_back({TrackEvent::started, next.id, start});
    return;
  }
}

std::vector<TrackEvent> AudioTrack::advance(double now) {
  std::vector<TrackEvent> out;
  for (;;) {
    if (playing_) {
      const double end = playing_start_ + playing_->duration_s;
      if (end > now) break;
      out.push_back({TrackEvent::finished, playing_->id, end});
      playing_.reset();
      start_next(end, now, out);
      if (!playing_) break;
    } else {
      if (queue_.empty()) break;
      start_next(now, now, out);
      if (!playing_) break;
    }
  }
  // Queued sounds whose deadline has passed go now, not when the track is free.
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (now > it->deadline_t + 1e-9) {
      out.push_back({TrackEvent::dropped, it->id, now});
      it = queue_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

std::vector<TrackEvent> AudioTrack::submit(const TrackItem& item, double now) {
  std::vector<TrackEvent> out = advance(now);
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (it->key == item.key) {
      out.push_back({TrackEvent::replaced, it->id, now});
      it = queue_.erase(it);
    } else {
      ++it;
    }
  }
  if (!playing_ && (item.warning || !held_)) {
    queue_.push_front(item);
    start_next(now, now, out);
    return out;
  }
  // An urgent sound cuts a normal one; a newer sound of the same kind (key) cuts the older one.
  if (playing_ && item.urgent && (!playing_->urgent || playing_->key == item.key)) {
    out.push_back({TrackEvent::interrupted, playing_->id, now});
    playing_.reset();
    queue_.push_front(item);
    start_next(now, now, out);
    return out;
  }
  // Urgent sounds after the urgent ones already waiting, before every normal one.
  auto pos = queue_.end();
  if (item.urgent) pos = std::find_if(queue_.begin(), queue_.end(), [](const TrackItem& q) { return !q.urgent; });
  queue_.insert(pos, item);
  return out;
}

std::vector<TrackEvent> AudioTrack::hold(bool held, double now) {
  std::vector<TrackEvent> out = advance(now);
  held_ = held;
  if (held && playing_ && !playing_->warning) {
    out.push_back({TrackEvent::interrupted, playing_->id, now, true});
    playing_.reset();
  }
  const std::vector<TrackEvent> next = advance(now);  // a warning waiting, or (let go) the rest
  out.insert(out.end(), next.begin(), next.end());
  return out;
}

std::vector<TrackEvent> AudioTrack::drain(double now, double* end) {
  std::vector<TrackEvent> out;
  held_ = false;
  double t = now;
  for (int guard = 0; guard < 100000; ++guard) {
    auto ev = advance(t);
    out.insert(out.end(), ev.begin(), ev.end());
    if (idle()) break;
    t = playing_ ? playing_start_ + playing_->duration_s : std::max(t, queue_.front().decided_t);
  }
  if (end) *end = t;
  return out;
}

}  // namespace t4t
