#pragma once
// A decision of the assistance system, as data: what the decision engine (t4t/assist/decision.h)
// decided, typed. The words the walker hears are made from it in one place, message_text()
// (t4t/assist/feedback.h); sim-bench compares these fields, never the words.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "t4t/assist/settings.h"

namespace t4t {

// The frames a decision summarises (frames == 0: none, e.g. an early warning of one frame).
struct CycleSpan {
  double start = 0, end = 0;
  int frames = 0;
  bool operator==(const CycleSpan& o) const { return start == o.start && end == o.end && frames == o.frames; }
};

struct Message {
  double t = 0;  // source time of the frame at which it was decided
  AssistFunction function = AssistFunction::object;
  FeedbackChannel channel = FeedbackChannel::speech;

  // What was decided, by function:
  //   obstacle      distance_m (the cycle's mean depth)
  //   transparency  class_name (glass door | glass wall | window)
  //   count         counts (class, n) in request order
  //   search/object class_name, third (where: kLeft/kForward/kRight), distance_m when known
  //   walkable      third (the direction to walk); or, when glass closes every open third,
  //                 blocked_by (the glass class) and third = where that glass is
  std::string class_name;
  int third = -1;  // -1: none
  std::optional<double> distance_m;
  std::string blocked_by;
  std::vector<std::pair<std::string, int>> counts;
  bool early = false;  // an early warning (consecutive frames), before its cycle's end
  CycleSpan cycle;

  std::string text;       // the words (message_text of the fields above; set by the pipeline)
  nlohmann::json detail;  // the numbers behind it (ratios, thresholds, areas, frames with depth)
};

// The event log's message line {"t", "function", "channel", "text", "detail"}: the typed fields go
// into detail under the keys class, direction, distance_m, blocked_by, glass_at, counts, early and
// cycle {start, end, frames}, beside the numbers. message_from_json reads such a line back (throws
// nlohmann::json::exception or t4t::Error on a malformed one).
nlohmann::ordered_json message_to_json(const Message& m);
Message message_from_json(const nlohmann::ordered_json& line);

}  // namespace t4t
