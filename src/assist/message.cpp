#include "t4t/assist/message.h"

#include <cmath>

#include "t4t/assist/measures.h"
#include "t4t/core/error.h"

namespace t4t {

namespace {
// Object positions are "left", "ahead", "right" (position_name); walking directions "left",
// "forward", "right" (third_name).
int third_of(const std::string& word) {
  if (word == "left") return kLeft;
  if (word == "ahead" || word == "forward") return kForward;
  if (word == "right") return kRight;
  throw Error("direction '" + word + "': expected left, ahead, forward or right");
}

bool is_object_like(AssistFunction f) { return f == AssistFunction::object || f == AssistFunction::search; }
}  // namespace

nlohmann::ordered_json message_to_json(const Message& m) {
  nlohmann::ordered_json d = nlohmann::ordered_json::object();
  if (!m.class_name.empty()) d["class"] = m.class_name;
  const bool has_third = m.third >= 0 && m.third < kNumThirds;
  if (m.function == AssistFunction::walkable) {
    if (!m.blocked_by.empty()) {
      d["direction"] = nullptr;  // no way to walk: the glass is said instead
      d["blocked_by"] = m.blocked_by;
      if (has_third) d["glass_at"] = position_name(m.third);
    } else if (has_third) {
      d["direction"] = third_name(m.third);
    }
  } else if (has_third) {
    d["direction"] = position_name(m.third);
  }
  if (m.distance_m) d["distance_m"] = *m.distance_m;
  else if (is_object_like(m.function)) d["distance_m"] = nullptr;
  if (m.function == AssistFunction::count) {
    nlohmann::ordered_json counts = nlohmann::ordered_json::object();
    for (const auto& [name, n] : m.counts) counts[name] = n;
    d["counts"] = counts;
  }
  if (m.early) d["early"] = true;
  if (m.cycle.frames > 0) d["cycle"] = {{"start", m.cycle.start}, {"end", m.cycle.end}, {"frames", m.cycle.frames}};
  if (m.detail.is_object())
    for (const auto& [k, v] : m.detail.items())
      if (!d.contains(k)) d[k] = v;
  return {{"t", m.t},
          {"function", function_name(m.function)},
          {"channel", channel_name(m.channel)},
          {"text", m.text},
          {"detail", d}};
}

Message message_from_json(const nlohmann::ordered_json& j) {
  Message m;
  m.t = j.at("t").get<double>();
  if (!std::isfinite(m.t)) throw Error("message time is not finite");
  m.function = parse_function(j.at("function").get<std::string>());
  m.channel = parse_channel(j.at("channel").get<std::string>());
  m.text = j.at("text").get<std::string>();
  const nlohmann::ordered_json d = j.value("detail", nlohmann::ordered_json::object());
  if (!d.is_object()) throw Error("message detail: expected an object");
  nlohmann::json rest = nlohmann::json::object();
  for (const auto& [k, v] : d.items()) {
    if (k == "class") m.class_name = v.get<std::string>();
    else if (k == "direction") {
      if (!v.is_null()) m.third = third_of(v.get<std::string>());
    } else if (k == "glass_at") m.third = third_of(v.get<std::string>());
    else if (k == "blocked_by") m.blocked_by = v.get<std::string>();
    else if (k == "distance_m") {
      if (!v.is_null()) m.distance_m = v.get<double>();
    } else if (k == "counts") {
      for (const auto& [name, n] : v.items()) m.counts.emplace_back(name, n.get<int>());
    } else if (k == "early") m.early = v.get<bool>();
    else if (k == "cycle") m.cycle = {v.at("start").get<double>(), v.at("end").get<double>(), v.at("frames").get<int>()};
    else rest[k] = v;
  }
  m.detail = std::move(rest);
  return m;
}

}  // namespace t4t
