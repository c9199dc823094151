#include "t4t/eval/robust.h"

#include <cmath>

#include <fmt/format.h>

#include "t4t/eval/plot.h"

namespace t4t {

namespace {
std::optional<double> mean_of(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string percent(const std::optional<double>& v) { return v ? fmt::format("{:.1f}", 100 * *v) : "-"; }
std::string ratio(const std::optional<double>& v) { return v ? fmt::format("{:.3f}", *v) : "-"; }
nlohmann::json value(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

const std::vector<std::string>& groups() {
  static const std::vector<std::string> g = {"noise", "blur", "weather", "digital"};
  return g;
}
}  // namespace

std::optional<double> RobustnessReport::corruption_mean(CorruptionKind kind) const {
  std::vector<double> v;
  for (const auto& s : scores)
    if (s.corruption.kind == kind) v.push_back(s.miou);
  return mean_of(v);
}

std::optional<double> RobustnessReport::severity_mean(int severity) const {
  std::vector<double> v;
  for (const auto& s : scores)
    if (s.corruption.severity == severity) v.push_back(s.miou);
  return mean_of(v);
}

std::optional<double> RobustnessReport::suite_mean() const {
  std::vector<double> v;
  for (const auto& s : scores) v.push_back(s.miou);
  return mean_of(v);
}

std::optional<double> RobustnessReport::mean_relative() const {
  const auto m = suite_mean();
  if (!m || !clean_miou || *clean_miou <= 0) return std::nullopt;
  return *m / *clean_miou;  // the mean of the ratios: every ratio has the same denominator
}

std::optional<CorruptionScore> RobustnessReport::worst_at(int severity) const {
  std::optional<CorruptionScore> worst;
  for (const auto& s : scores)
    if (s.corruption.severity == severity && (!worst || s.miou < worst->miou)) worst = s;
  return worst;
}

std::string robustness_table_markdown(const RobustnessReport& r, const std::string& title) {
  std::string out;
  if (!title.empty()) out += title + "\n\n";
  if (r.clean_miou) out += fmt::format("clean mIoU {:.2f}%, pixel accuracy {:.2f}%\n\n", 100 * *r.clean_miou, 100 * r.clean_pixel_accuracy.value_or(0));
  out += "| corruption | group | s1 | s2 | s3 | s4 | s5 | mean mIoU (%) | relative |\n|---|---|---|---|---|---|---|---|---|\n";
  auto relative = [&](const std::optional<double>& m) -> std::optional<double> {
    if (!m || !r.clean_miou || *r.clean_miou <= 0) return std::nullopt;
    return *m / *r.clean_miou;
  };
  for (const auto& info : corruption_suite()) {
    const auto m = r.corruption_mean(info.kind);
    if (!m) continue;
    out += "| " + info.name + " | " + info.group + " |";
    for (int sev = 1; sev <= kCorruptionSeverities; ++sev) {
      std::optional<double> v;
      for (const auto& s : r.scores)
        if (s.corruption.kind == info.kind && s.corruption.severity == sev) v = s.miou;
      out += " " + percent(v) + " |";
    }
    out += " " + percent(m) + " | " + ratio(relative(m)) + " |\n";
  }
  out += "| **mean** | |";
  for (int sev = 1; sev <= kCorruptionSeverities; ++sev) out += " " + percent(r.severity_mean(sev)) + " |";
  out += " **" + percent(r.suite_mean()) + "** | **" + ratio(r.mean_relative()) + "** |\n";
  out += "\n";
  out += fmt::format("suite mean mIoU {}%, mean relative robustness (corrupted / clean) {}", percent(r.suite_mean()),
                     ratio(r.mean_relative()));
  if (const auto w = r.worst_at(3); w && r.clean_miou && *r.clean_miou > 0)
    out += fmt::format("; lowest at severity 3: {} {:.1f}% ({:.3f} of clean)", corruption_info(w->corruption.kind).name,
                       100 * w->miou, w->miou / *r.clean_miou);
  out += "\n";
  return out;
}

nlohmann::json robustness_json(const RobustnessReport& r, const nlohmann::json& extra) {
  nlohmann::json j = extra.is_object() ? extra : nlohmann::json::object();
  j["clean"] = {{"mIoU", value(r.clean_miou)}, {"pixel_accuracy", value(r.clean_pixel_accuracy)}};
  auto relative = [&](double m) -> nlohmann::json {
    if (!r.clean_miou || *r.clean_miou <= 0) return nullptr;
    return m / *r.clean_miou;
  };
  nlohmann::json scores = nlohmann::json::array();
  for (const auto& s : r.scores)
    scores.push_back({{"corruption", corruption_info(s.corruption.kind).name},
                      {"name", s.corruption.name()},
                      {"severity", s.corruption.severity},
                      {"mIoU", s.miou},
                      {"pixel_accuracy", s.pixel_accuracy},
                      {"relative", relative(s.miou)}});
  j["scores"] = scores;
  nlohmann::json per_corruption = nlohmann::json::object();
  for (const auto& info : corruption_suite())
    if (const auto m = r.corruption_mean(info.kind)) per_corruption[info.name] = {{"mIoU", *m}, {"relative", relative(*m)}};
  j["per_corruption"] = per_corruption;
  nlohmann::json per_severity = nlohmann::json::object();
  for (int sev = 1; sev <= kCorruptionSeverities; ++sev)
    if (const auto m = r.severity_mean(sev)) per_severity[std::to_string(sev)] = {{"mIoU", *m}, {"relative", relative(*m)}};
  j["per_severity"] = per_severity;
  j["suite_mean"] = value(r.suite_mean());
  j["mean_relative"] = value(r.mean_relative());
  if (const auto w = r.worst_at(3))
    j["worst_at_severity_3"] = {{"corruption", corruption_info(w->corruption.kind).name}, {"mIoU", w->miou}, {"relative", relative(w->miou)}};
  else
    j["worst_at_severity_3"] = nullptr;
  return j;
}

void write_robustness_plot(const fs::path& path, const RobustnessReport& r, const std::string& title) {
  std::vector<PlotPanel> panels;
  std::vector<PlotSeries> series;
  for (size_t g = 0; g < groups().size(); ++g) {
    PlotPanel p;
    p.title = groups()[g];
    p.x_label = "severity (0 = clean)";
    p.y_label = "mIoU (%)";
    panels.push_back(p);
    for (const auto& info : corruption_suite()) {
      if (info.group != groups()[g]) continue;
      PlotSeries s;
      s.label = info.name;
      s.panel = static_cast<int>(g);
      if (r.clean_miou) s.x.push_back(0), s.y.push_back(100 * *r.clean_miou);
      for (int sev = 1; sev <= kCorruptionSeverities; ++sev)
        for (const auto& sc : r.scores)
          if (sc.corruption.kind == info.kind && sc.corruption.severity == sev) s.x.push_back(sev), s.y.push_back(100 * sc.miou);
      if (s.x.size() > (r.clean_miou ? 1u : 0u)) series.push_back(std::move(s));
    }
  }
  // panels without a series are dropped (their indices renumbered)
  std::vector<PlotPanel> used;
  std::vector<int> index(panels.size(), -1);
  for (size_t g = 0; g < panels.size(); ++g)
    for (const auto& s : series)
      if (s.panel == static_cast<int>(g)) {
        index[g] = static_cast<int>(used.size());
        used.push_back(panels[g]);
        break;
      }
  for (auto& s : series) s.panel = index[static_cast<size_t>(s.panel)];
  if (!used.empty() && !title.empty()) used.front().title = title + ": " + used.front().title;
  if (used.empty()) {
    PlotPanel p;
    p.title = title.empty() ? "no corruption scored" : title;
    p.x_label = "severity (0 = clean)";
    p.y_label = "mIoU (%)";
    used.push_back(p);
  }
  write_training_plot(path, series, used, 900, 300);
}

}  // namespace t4t
