// Voice commands with pocketsphinx: grammar, dictionary, utterance segmentation, two-pass
// confidence, confirmation of safety-off commands, and the WAV / ALSA inputs (see voice.h).
#include "t4t/assist/voice.h"

#include <algorithm>
#include <iterator>
#include <limits>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <optional>
#include <fstream>
#include <set>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "assist/control/denoise.h"
#include "assist/control/sphinx.h"
#include "assist/feedback/process.h"
#include "t4t/assist/feedback.h"
#include "t4t/assist/measures.h"
#include "t4t/core/error.h"


extern char** environ;

namespace t4t {
namespace {

constexpr int kRate = VoiceRecognizer::kSampleRate;
constexpr int kFrame = kRate / 100;  // 10 ms, pocketsphinx's frame rate

std::vector<std::string> words_of(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string join(const std::vector<std::string>& v, size_t from = 0, const char* sep = " ") {
  std::string s;
  for (size_t i = from; i < v.size(); ++i) s += (s.empty() ? "" : sep) + v[i];
  return s;
}

// ---------------------------------------------------------------------------------------------
// The vocabulary: spoken phrases -> the engine's words.
struct Vocabulary {
  std::map<std::string, std::string> functions;  // "glass" -> "transparency"
  std::map<std::string, std::string> classes;    // "bottle" -> "water bottle"
  std::vector<std::string> simple = {"mute", "unmute", "repeat", "status", "louder", "quieter", "faster", "slower"};
};

Vocabulary make_vocabulary(const VoiceSettings& s) {
  Vocabulary v;
  // Words that sound alike in noise are kept apart: "path" (P AE TH) went for "glass" (G L AE S)
  // at 10 dB, so the walkable function is called by its own name only.
  v.functions = {{"obstacle", "obstacle"},         {"obstacles", "obstacle"}, {"glass", "transparency"},
                 {"transparency", "transparency"}, {"walkable", "walkable"},  {"object", "object"},
                 {"objects", "object"}};
  // The engine's object classes (search and count take only these), each by its full name: the
  // head words of compound names ("jar", "tank", "box", "bowl", "bottle") were taken for other
  // short class names ("cup" for "jar", "box" for "bottle").
  for (const std::string& name : object_names()) v.classes[name] = name;
  for (const std::string& c : s.extra_classes) v.classes[c] = c;
  return v;
}

std::string jsgf_alternatives(const std::vector<std::string>& phrases) {
  return "(" + join(phrases, 0, " | ") + ")";
}

// The commands after the wake word (or alone, push-to-talk); `answer`: the grammar while a
// question waits, where a bare yes / no counts too.
std::string make_grammar(const VoiceSettings& s, const Vocabulary& v, bool answer) {
  std::vector<std::string> fn, cls;
  for (const auto& [spoken, _] : v.functions) fn.push_back(spoken);
  for (const auto& [spoken, _] : v.classes) cls.push_back(spoken);
  std::string g = "#JSGF V1.0;\ngrammar t4t;\n";
  g += "<function> = " + jsgf_alternatives(fn) + ";\n";
  g += "<class> = " + jsgf_alternatives(cls) + ";\n";
  g += "<command> = " + join(v.simple, 0, " | ") +
       " | on <function> | off <function> | search <class> | search off | count [<class>] | yes | no;\n";
  const std::string wake = s.push_to_talk ? "<command>" : s.wake_word + " <command>";
  g += "public <utterance> = " + wake + (answer ? " | yes | no" : "") + ";\n";
  return g;
}

// Every phrase of <command> with the engine's command it means ("off glass" -> "off transparency").
std::vector<std::pair<std::string, std::string>> command_phrases(const Vocabulary& v) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& w : v.simple) out.emplace_back(w, w);
  for (const char* onoff : {"on", "off"})
    for (const auto& [spoken, fn] : v.functions) out.emplace_back(std::string(onoff) + " " + spoken, std::string(onoff) + " " + fn);
  for (const auto& [spoken, cls] : v.classes) out.emplace_back("search " + spoken, "search " + cls);
  out.emplace_back("search off", "search off");
  out.emplace_back("count", "count");
  for (const auto& [spoken, cls] : v.classes) out.emplace_back("count " + spoken, "count " + cls);
  out.emplace_back("yes", "yes");
  out.emplace_back("no", "no");
  return out;
}

// The grammar of make_grammar without the phrases of one command: its best path is the best
// other command, whose score against the heard one's is the margin.
std::string make_rival_grammar(const VoiceSettings& s, const Vocabulary& v, bool answer, const std::string& without) {
  std::vector<std::string> phrases;
  for (const auto& [phrase, command] : command_phrases(v))
    if (command != without) phrases.push_back(phrase);
  std::string g = "#JSGF V1.0;\ngrammar t4t;\n";
  g += "<command> = " + jsgf_alternatives(phrases) + ";\n";
  const std::string wake = s.push_to_talk ? "<command>" : s.wake_word + " <command>";
  std::string bare;
  for (const char* yn : {"yes", "no"})
    if (answer && without != yn) bare += std::string(" | ") + yn;
  g += "public <utterance> = " + wake + bare + ";\n";
  return g;
}

// The wake word and then any of the grammar's words, as many as come: the search of an utterance
// still under way, or cut short (is it addressed to us?).
std::string make_wake_grammar(const VoiceSettings& s, const std::set<std::string>& words) {
  std::vector<std::string> rest;
  for (const auto& w : words)
    if (w != s.wake_word) rest.push_back(w);
  std::string g = "#JSGF V1.0;\ngrammar t4t;\n";
  g += "<word> = " + jsgf_alternatives(rest) + ";\n";
  g += "public <utterance> = " + s.wake_word + " <word>*;\n";
  return g;
}

// "navigator off glass" -> "off transparency"; "" when the words are no command.
std::string command_of(const std::vector<std::string>& w, const Vocabulary& v) {
  if (w.empty()) return "";
  const std::string rest = join(w, 1);
  if (w.size() == 1 && (std::find(v.simple.begin(), v.simple.end(), w[0]) != v.simple.end() || w[0] == "yes" ||
                        w[0] == "no" || w[0] == "count"))
    return w[0];
  if ((w[0] == "on" || w[0] == "off") && w.size() == 2 && v.functions.count(w[1])) return w[0] + " " + v.functions.at(w[1]);
  if (w[0] == "search" && rest == "off") return "search off";
  if ((w[0] == "search" || w[0] == "count") && v.classes.count(rest)) return w[0] + " " + v.classes.at(rest);
  return "";
}

// The question for a command that switches a safety function off, or "".
std::string confirmation_question(const std::string& command) {
  if (command == "off obstacle") return "obstacle warnings off? say yes";
  if (command == "off transparency") return "glass warnings off? say yes";
  if (command == "mute") return "mute? say yes";
  return "";
}

// The dictionary: the grammar's words with their pronunciations from the model's dictionary
// (all variants), plus the words it lacks.
// configs/voice_pronunciations.dict, compiled in (cmake/voice_pronunciations.cmake): word -> its
// phones, variants split by '|' in the file's order.
std::map<std::string, std::string> own_pronunciations() {
  static const char* const kFile =
#include "t4t_voice_pronunciations.inc"
      ;
  std::map<std::string, std::string> own;
  std::istringstream in(kFile);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(";;;", 0) == 0 || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const size_t sp = line.find(' ');
    std::string word = line.substr(0, sp);
    word = word.substr(0, word.find('('));
    const std::string phones = sp == std::string::npos ? "" : line.substr(sp + 1);
    std::string& all = own[word];
    all += (all.empty() ? "" : "|") + phones;
  }
  return own;
}

std::string make_dictionary(const std::string& cmudict_path, const std::set<std::string>& words,
                            const std::map<std::string, std::string>& extra) {
  std::map<std::string, std::string> own = own_pronunciations();
  for (const auto& [w, p] : extra) own[w] = p;
  std::ifstream in(cmudict_path);
  check(in.good(), "voice: cannot read the pronunciation dictionary '" + cmudict_path +
                       "' (install pocketsphinx-en-us, or set the model directory)");
  std::string out;
  std::set<std::string> found;
  for (std::string line; std::getline(in, line);) {
    const size_t sp = line.find(' ');
    if (sp == std::string::npos) continue;
    std::string w = line.substr(0, sp);
    const size_t paren = w.find('(');
    const std::string base = paren == std::string::npos ? w : w.substr(0, paren);
    if (!words.count(base) || own.count(base)) continue;
    out += line + "\n";
    found.insert(base);
  }
  for (const auto& w : words) {
    if (own.count(w)) {
      std::istringstream variants(own.at(w));
      int k = 0;
      for (std::string v; std::getline(variants, v, '|'); ++k)
        out += (k == 0 ? w : fmt::format("{}({})", w, k + 1)) + " " + v + "\n";
    } else if (!found.count(w)) {
      throw Error("voice: the word '" + w + "' is not in the dictionary " + cmudict_path +
                  "; give its CMU phones in VoiceSettings::pronunciations");
    }
  }
  return out;
}

// The energy of each 10 ms frame of `audio`, dB.
std::vector<double> frame_db(const std::vector<int16_t>& audio) {
  std::vector<double> db;
  for (size_t i = 0; i + kFrame <= audio.size(); i += kFrame) {
    double e = 0;
    for (int k = 0; k < kFrame; ++k) e += static_cast<double>(audio[i + k]) * audio[i + k];
    db.push_back(10 * std::log10(e / kFrame + 1.0));
  }
  return db;
}

// The signal-to-noise ratio of an utterance whose frame energies are `sorted` (ascending), dB: its
// loud frames (95th percentile) over its quiet ones (10th percentile: the lead-in and the pause
// that ended it).
double snr_of_sorted(const std::vector<double>& sorted) {
  if (sorted.size() < 10) return 0;
  return sorted[sorted.size() * 95 / 100] - sorted[sorted.size() / 10];
}

double utterance_snr_db(const std::vector<int16_t>& audio) {
  std::vector<double> db = frame_db(audio);
  std::sort(db.begin(), db.end());
  return snr_of_sorted(db);
}

// A push-to-talk press's audio cut to its speech: from kLeadFrames before the first to kTailFrames
// after the last 10 ms frame kStartDb over the press's own floor (its 10th percentile). The button
// is pressed before speaking and let go after: a press of "search door" held 0.3 s before and 0.4 s
// after the words decoded as "slower" (the batch CMN over that much silence and a first word that
// silence can absorb); cut, it decodes as with the wake word (development set, every threshold
// open: clean 199 -> 235 of 240 first choices right, white 216 -> 225, babble 166 -> 171). What is
// cut before the speech is the noise sample for the noise filter. Empty speech: nothing was said.
struct PressAudio {
  std::vector<int16_t> speech, before;
  double offset_s = 0;  // where the speech starts in the press
  double snr_db = 0;    // the whole press's (utterance_snr_db: the cut keeps too little of the pause)
};
PressAudio cut_to_speech(const std::vector<int16_t>& audio) {
  constexpr double kStartDb = 9, kMinDb = 30;
  constexpr size_t kLeadFrames = 5, kTailFrames = 10;
  const std::vector<double> db = frame_db(audio);
  PressAudio out;
  if (db.empty()) return out;
  std::vector<double> sorted = db;
  std::sort(sorted.begin(), sorted.end());
  const double floor = sorted[sorted.size() / 10];
  out.snr_db = snr_of_sorted(sorted);
  size_t first = db.size(), last = 0;
  for (size_t f = 0; f < db.size(); ++f)
    if (db[f] > floor + kStartDb && db[f] > kMinDb) first = std::min(first, f), last = f;
  if (first == db.size()) return out;
  const size_t a = (first > kLeadFrames ? first - kLeadFrames : 0) * kFrame;
  const size_t b = std::min(audio.size(), (last + 1 + kTailFrames) * kFrame);
  out.speech.assign(audio.begin() + static_cast<long>(a), audio.begin() + static_cast<long>(b));
  out.before.assign(audio.begin(), audio.begin() + static_cast<long>(a));
  out.offset_s = static_cast<double>(a) / kRate;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Utterances from the stream: an energy detector against a tracked noise floor. An utterance
// starts when the energy rises kStartDb over the floor; it ends after kHangFrames of pause, where a
// pause is energy (smoothed over 100 ms) near the floor or, in babble that keeps the floor busy,
// kDropDb below the utterance's own speech level (speech at 10 dB over babble ends there too).
class Segmenter {
 public:
  // Returns true when an utterance ended with this frame (take it with take()): by a pause, or cut()
  // by the system's own speech (`ignored`: its frames are no speech), with what came before it.
  bool frame(const int16_t* x, double t, bool ignored) {
    if (ignored) {
      const bool cut = in_speech_ && audio_.size() >= kMinCutFrames * kFrame;
      if (cut) {
        in_speech_ = false;
        cut_ = true;
        end_t_ = t;
        loud_run_ = quiet_run_ = 0;
      } else if (in_speech_) {
        drop();
      }
      pre_.clear();
      noise_.clear();
      return cut;
    }
    double e = 0;
    for (int i = 0; i < kFrame; ++i) e += static_cast<double>(x[i]) * x[i];
    e /= kFrame;
    const double db = 10 * std::log10(e + 1.0);
    smooth_[smooth_pos_++ % smooth_.size()] = e;
    double es = 0;
    for (double v : smooth_) es += v;
    const double db_smooth = 10 * std::log10(es / smooth_.size() + 1.0);
    // The noise floor: the 20th percentile of the last 3 s. It follows steady noise and babble (a
    // minimum would sit far under babble, which then never ends an utterance).
    history_[hist_pos_++ % history_.size()] = db;
    const size_t filled = std::min(hist_pos_, history_.size());
    if (hist_pos_ % 10 == 1 || filled < history_.size()) {
      sorted_.assign(history_.begin(), history_.begin() + filled);
      std::nth_element(sorted_.begin(), sorted_.begin() + filled / 5, sorted_.end());
      floor_ = sorted_[filled / 5];
    }
    const bool loud = db > floor_ + kStartDb && db > kMinDb;
    if (!in_speech_) {
      pre_.insert(pre_.end(), x, x + kFrame);
      if (pre_.size() > kPreFrames * kFrame) {  // the frame that leaves the lead-in: the pause before
        noise_.insert(noise_.end(), pre_.begin(), pre_.begin() + kFrame);
        if (noise_.size() > kNoiseFrames * kFrame) noise_.erase(noise_.begin(), noise_.begin() + kFrame);
        pre_.erase(pre_.begin(), pre_.begin() + kFrame);
      }
      loud_run_ = loud ? loud_run_ + 1 : 0;
      if (loud_run_ >= kStartFrames && hist_pos_ >= kCalibrationFrames) {  // the first second: the floor
        in_speech_ = true;
        cut_ = false;
        onset_frame_ = pre_.size() / kFrame - kStartFrames;
        audio_ = pre_;
        pre_.clear();
        utterance_noise_ = noise_;
        start_t_ = t - (audio_.size() / kFrame - 1) * 0.01;
        quiet_run_ = 0;
        level_ = db_smooth;
        start_floor_ = floor_;
      }
      return false;
    }
    audio_.insert(audio_.end(), x, x + kFrame);
    level_ = std::max(level_, db_smooth);  // the speech level: the loudest 100 ms so far
    const double pause = std::max(floor_ + kEndDb, level_ - kDropDb);
    quiet_run_ = db_smooth > pause ? 0 : quiet_run_ + 1;
    if (quiet_run_ >= kHangFrames || audio_.size() >= kMaxFrames * kFrame) {
      in_speech_ = false;
      end_t_ = t + 0.01;
      loud_run_ = 0;
      return true;
    }
    return false;
  }
  // The utterance in progress as if it ended now (end of the audio); false if none.
  bool flush(double t) {
    if (!in_speech_ || audio_.size() < 20 * kFrame) return drop(), false;
    in_speech_ = false;
    end_t_ = t;
    return true;
  }
  std::vector<int16_t> take() { return std::move(audio_); }
  // The utterance so far (while in_speech()).
  const std::vector<int16_t>& audio() const { return audio_; }
  // Whether the utterance last ended was cut by the system's speech rather than ended by a pause.
  bool cut() const { return cut_; }
  // The 10 ms frame of the utterance's audio where its loud run began (after the lead-in).
  int onset_frame() const { return static_cast<int>(onset_frame_); }
  // Up to 1 s of the audio before the utterance's lead-in, without speech (for the noise spectrum).
  const std::vector<int16_t>& noise() const { return utterance_noise_; }
  bool in_speech() const { return in_speech_; }
  double start_t() const { return start_t_; }
  // The utterance's loudest 100 ms over the noise floor before it (the last 3 s), dB.
  double snr_db() const { return level_ - start_floor_; }
  double end_t() const { return end_t_; }

 private:
  void drop() {
    in_speech_ = false;
    cut_ = false;
    audio_.clear();
    loud_run_ = quiet_run_ = 0;
  }
  static constexpr double kStartDb = 9, kEndDb = 5, kMinDb = 30;  // 30 dB: |x| ~ 30 of 32767
  static constexpr double kDropDb = 12;
  static constexpr size_t kCalibrationFrames = 100;
  static constexpr size_t kStartFrames = 4, kHangFrames = 40, kPreFrames = 25, kMaxFrames = 600;
  static constexpr size_t kNoiseFrames = 100;
  static constexpr size_t kMinCutFrames = 40;  // a cut utterance shorter than its lead-in and 0.15 s: dropped
  bool cut_ = false;
  size_t onset_frame_ = 0;
  std::array<double, 10> smooth_{};
  size_t smooth_pos_ = 0;
  double level_ = 0, start_floor_ = 0;
  bool in_speech_ = false;
  std::array<double, 300> history_{};
  size_t hist_pos_ = 0;
  std::vector<double> sorted_;
  double floor_ = 0, start_t_ = 0, end_t_ = 0;
  size_t loud_run_ = 0, quiet_run_ = 0;
  std::vector<int16_t> pre_, audio_, noise_, utterance_noise_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
struct VoiceRecognizer::Impl {
  VoiceSettings settings;
  Vocabulary vocab;
  std::string grammar, answer_grammar;
  std::string dict;  // the dictionary's lines (the grammar's words)
  std::filesystem::path dict_path;
  Segmenter seg;
  std::vector<int16_t> carry;  // samples short of a whole frame
  double carry_t = 0;
  std::atomic<bool> ptt{false};
  std::function<bool(double)> talk_source;  // the talk button at an audio time (push-to-talk)
  bool ptt_active = false;   // a push-to-talk utterance is being recorded
  bool ptt_spoiled = false;  // ... and the system spoke over its speech: "say again" at the release
  bool ptt_held = false;     // the talk button held at the last frame
  bool ptt_too_long = false; // held past push_to_talk_max_s: not listened to until let go
  double dead_since = -1, sound_since = -1;  // the current run of digital silence or of sound (-1: none)
  bool microphone_silent = false;            // said, and not yet back
  std::vector<int16_t> ptt_audio;
  double ptt_start = 0, ptt_held_since = 0;
  double speaking_until = -1e30;  // the system's speech, plus a margin for echo
  // Wake-word mode: the utterance under way began with a confident wake word (checked at
  // kWakeCheckS of it): the system's sentences wait until it is decoded (addressed()).
  std::atomic<bool> addressed{false};
  size_t wake_checks = 0;  // of the utterance under way
  struct WakeHeard {
    bool heard = false;
    double confidence = 0;
    std::string words;
  };
  WakeHeard addressed_by;
  struct Pending {
    std::string command;
    double deadline = 0;
  };
  std::optional<Pending> pending;
  std::unique_ptr<detail::SphinxDecoder> decoder;
  // The wearer's enrolled model (control.voice.enrolled_model_dir), for quiet utterances; none: `decoder`
  std::unique_ptr<detail::SphinxDecoder> enrolled;
  const bool debug = std::getenv("T4T_VOICE_DEBUG") != nullptr;

  struct Decoded {
    std::vector<std::string> words;
    double wake_conf = 0, command_conf = 0, margin = 0, snr_db = 0;
    double stray_s = 0;         // seconds the path takes as silence or noise that fit speech better
    std::vector<VoiceWord> path;
    bool agree = true;          // the front ends (denoised twice) heard the same command
    std::string second_heard;   // the second front end's words
    bool enrolled = false;      // by the wearer's enrolled model
  };

  explicit Impl(const VoiceSettings& s) : settings(s), vocab(make_vocabulary(s)),
        grammar(make_grammar(s, vocab, false)), answer_grammar(make_grammar(s, vocab, true)) {
    if (!voice_available())
      throw Error("voice input needs pocketsphinx: install libpocketsphinx-dev and pocketsphinx-en-us "
                  "(scripts/install_deps.sh) and rebuild");
    const std::filesystem::path model = settings.model_dir;
    check(std::filesystem::exists(model / "en-us" / "mdef"),
          "voice: no acoustic model in '" + (model / "en-us").string() + "' (install pocketsphinx-en-us)");
    std::set<std::string> words = {"on", "off", "search", "count", "yes", "no"};
    if (!settings.push_to_talk) words.insert(settings.wake_word);
    for (const auto& w : vocab.simple) words.insert(w);
    for (const auto& [spoken, _] : vocab.functions) words.insert(spoken);
    for (const auto& [spoken, _] : vocab.classes)
      for (const auto& w : words_of(spoken)) words.insert(w);
    dict = make_dictionary((model / "cmudict-en-us.dict").string(), words, settings.pronunciations);
    char tmpl[] = "/tmp/t4t-voice-XXXXXX";
    const int fd = ::mkstemp(tmpl);
    check(fd >= 0, std::string("voice: cannot write the dictionary: ") + std::strerror(errno));
    dict_path = tmpl;
    const bool written = ::write(fd, dict.data(), dict.size()) == static_cast<ssize_t>(dict.size());
    ::close(fd);
    check(written, "voice: cannot write the dictionary " + dict_path.string());
    // a decoder of the acoustic model in `dir`/en-us (the dictionary and phone model are model_dir's)
    auto make_decoder = [&](const std::filesystem::path& dir) {
      return std::make_unique<detail::SphinxDecoder>((dir / "en-us").string(), dict_path.string(), grammar,
                                                     answer_grammar, (model / "en-us-phone.lm.bin").string(),
                                                     settings.decoder_args);
    };
    decoder = make_decoder(model);
    const std::string wake_grammar = settings.push_to_talk ? "" : make_wake_grammar(settings, words);
    if (!wake_grammar.empty()) decoder->add_grammar("wake", wake_grammar);
    if (!settings.enrolled_model_dir.empty()) {
      const std::filesystem::path own = settings.enrolled_model_dir;
      check(std::filesystem::exists(own / "en-us" / "means") && std::filesystem::exists(own / "en-us" / "mdef"),
            "voice: control.voice.enrolled_model_dir '" + own.string() +
                "' holds no enrolled model (expected en-us/means and en-us/mdef, as scripts/voice_enroll.sh writes)");
      enrolled = make_decoder(own);
      if (!wake_grammar.empty()) enrolled->add_grammar("wake", wake_grammar);
    }
  }

  ~Impl() {
    enrolled.reset();
    decoder.reset();
    if (!dict_path.empty()) std::filesystem::remove(dict_path);
  }

  // Decodes one utterance as it is: the grammar's words and the confidences of the wake word and
  // the command, by `ps` (the stock model's decoder, or the enrolled one).
  Decoded decode_audio(const std::vector<int16_t>& audio, detail::SphinxDecoder& ps) {
    Decoded d;
    std::string hyp;
    const auto t0 = std::chrono::steady_clock::now();
    double best = 0;
    const bool answering = pending.has_value();
    const auto words = ps.decode(answering ? "answer" : "commands", audio, &hyp, &best);
    d.words = words_of(hyp);
    if (debug && d.words.empty()) fmt::print(stderr, "voice debug: {} frames, no path through the grammar\n", audio.size() / kFrame);
    if (d.words.empty()) return d;
    {  // the margin over the best other command
      const bool woke = settings.push_to_talk || d.words.size() > 1;
      const std::vector<std::string> cw(d.words.begin() + (settings.push_to_talk || !woke ? 0 : 1), d.words.end());
      const std::string command = command_of(cw, vocab);
      const std::string name = (answering ? "a:" : "c:") + command;
      if (!ps.has_grammar(name)) ps.add_grammar(name, make_rival_grammar(settings, vocab, answering, command));
      std::string rival;
      double second = 0;
      ps.decode(name, audio, &rival, &second);
      d.margin = rival.empty() ? 1e3 : best - second;
      if (debug) fmt::print(stderr, "voice debug: '{}' {:.1f}, rival '{}' {:.1f}\n", hyp, best, rival, second);
    }
    const auto t1 = std::chrono::steady_clock::now();
    const auto phones = ps.decode("phones", audio, nullptr);
    const auto t2 = std::chrono::steady_clock::now();
    auto phone_score = [&](int sf, int ef) { return phone_fit(phones, sf, ef); };
    double wake_g = 0, wake_p = 0, cmd_g = 0, cmd_p = 0;
    int wake_n = 0, cmd_n = 0;
    bool first = true;
    const bool has_wake = !settings.push_to_talk && d.words.size() > 1;
    for (const auto& s : words) {
      const int n = s.ef - s.sf + 1;
      d.path.push_back(VoiceWord{s.word, s.sf * 0.01, (s.ef + 1) * 0.01, word_confidence(s, phones)});
      if (s.word.empty() || s.word[0] == '<' || s.word[0] == '[') {  // silence and fillers
        // ones the free phones fit far better: speech the command does not account for
        const VoiceWord& w = d.path.back();
        if (!s.word.empty() && w.confidence < settings.stray_confidence) d.stray_s += w.end - w.start;
        continue;
      }
      if (first && has_wake) {
        wake_g += s.ascr, wake_p += phone_score(s.sf, s.ef), wake_n += n;
      } else {
        cmd_g += s.ascr, cmd_p += phone_score(s.sf, s.ef), cmd_n += n;
      }
      first = false;
    }
    auto per_frame = [](double g, double p, int n) { return n > 0 ? (g - p) / n : -1e9; };
    if (debug) {
      std::string a, b;
      for (const auto& s : words) a += fmt::format(" {}[{}-{}:{:.0f}/{:.0f}]", s.word, s.sf, s.ef, s.ascr, phone_score(s.sf, s.ef));
      for (const auto& s : phones) b += fmt::format(" {}", s.word);
      fmt::print(stderr, "voice debug: {} frames ({:.2f} s + {:.2f} s);{}\n  phones:{}\n", audio.size() / kFrame,
                 std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(), a, b);
    }
    d.wake_conf = has_wake ? per_frame(wake_g, wake_p, wake_n) : 0;
    d.command_conf = per_frame(cmd_g, cmd_p, cmd_n);
    // the margin per frame of the command's words: a long command's margin is not worth more than a
    // short one's for it (1000 stays 1000: no other command within the beam)
    if (d.margin < 1e3) d.margin /= std::max(cmd_n, 1);
    return d;
  }

  // The free phone loop's acoustic score over frames [sf, ef], shared out by overlap.
  static double phone_fit(const std::vector<detail::SphinxDecoder::Seg>& phones, int sf, int ef) {
    double s = 0;
    for (const auto& p : phones) {
      const int a = std::max(sf, p.sf), b = std::min(ef, p.ef);
      if (b < a) continue;
      s += p.ascr * (b - a + 1) / (p.ef - p.sf + 1);
    }
    return s;
  }
  // One word of a path: its acoustic log-likelihood per frame against the free phones over it.
  static double word_confidence(const detail::SphinxDecoder::Seg& w, const std::vector<detail::SphinxDecoder::Seg>& phones) {
    return (w.ascr - phone_fit(phones, w.sf, w.ef)) / (w.ef - w.sf + 1);
  }
  // The noise filter with the spectrum of the pause before the utterance held fixed (steady noise).
  static detail::DenoiseSettings fixed_noise_filter() {
    detail::DenoiseSettings fixed;
    fixed.track_noise = false;
    fixed.min_gain_db = -20;
    return fixed;
  }

  // Whether `raw` (an utterance under way, or cut short) begins with a confident wake word: the
  // search "wake" (the wake word, then any of the grammar's words), its confidence measured as
  // decode_audio does and held to the same threshold; a noisy one through the noise filter of the
  // pause's spectrum held fixed. The wake word must start where the speech did (`onset`, a frame):
  // one after other words ("the navigator on the ship") is talk, not addressed to us.
  WakeHeard wake_in(const std::vector<int16_t>& raw, const std::vector<int16_t>& noise, double snr_db, int onset) {
    WakeHeard w;
    const bool noisy = snr_db < settings.noisy_below_snr_db;
    const bool filter = settings.denoise && noisy;
    detail::SphinxDecoder& ps = !filter && enrolled ? *enrolled : *decoder;
    const std::vector<int16_t> filtered = filter ? detail::denoise(raw, noise, fixed_noise_filter()) : std::vector<int16_t>{};
    const std::vector<int16_t>& audio = filter ? filtered : raw;
    std::string hyp;
    const auto segs = ps.decode("wake", audio, &hyp);
    if (hyp.empty()) return w;
    const auto phones = ps.decode("phones", audio, nullptr);
    for (const auto& s : segs) {
      if (s.word.empty() || s.word[0] == '<' || s.word[0] == '[' || s.word[0] == '(') continue;  // silence, fillers
      w.confidence = word_confidence(s, phones);  // the first word: the wake word
      w.words = hyp;
      w.heard = w.confidence >= (noisy ? settings.noisy_wake_threshold : settings.wake_threshold) &&
                s.sf <= onset + kWakeLateFrames;
      break;
    }
    if (debug) {
      std::string a;
      for (const auto& s : segs)
        a += fmt::format(" {}[{}-{}:{:.1f}]", s.word, s.sf, s.ef, word_confidence(s, phones));
      fmt::print(stderr, "voice debug: wake search over {} frames: '{}' {:.2f}{};{}\n", audio.size() / kFrame, hyp,
                 w.confidence, w.heard ? " (addressed)" : "", a);
    }
    return w;
  }

  // Wake-word mode, an utterance under way: once it is kWakeCheckS[i] long, is it addressed to us?
  // While a question waits ("glass warnings off? say yes"), any utterance in its time is, from its
  // start: the answer needs no wake word.
  void listen_for_wake(double t, std::vector<VoiceEvent>& out) {
    if (addressed) return;
    if (pending && seg.start_t() <= pending->deadline) {
      addressed_by = WakeHeard{true, 0, ""};
      addressed = true;
      out.push_back(prompt(t + 0.01, seg.start_t(), "", "addressed"));
      return;
    }
    if (wake_checks >= kWakeCheckS.size()) return;
    if (seg.audio().size() < static_cast<size_t>(kWakeCheckS[wake_checks] * kRate)) return;
    ++wake_checks;
    const WakeHeard w = wake_in(seg.audio(), seg.noise(), seg.snr_db(), seg.onset_frame());
    if (!w.heard) return;
    addressed_by = w;
    addressed = true;
    VoiceEvent e = prompt(t + 0.01, seg.start_t(), "", "addressed");
    e.heard = w.words;
    e.wake_confidence = w.confidence;
    out.push_back(e);
  }
  void utterance_over() {
    addressed = false;
    wake_checks = 0;
  }

  // Wake-word mode: an utterance cut short at end_t by the system's own speech (its frames are not
  // listened to). Addressed to us (the wake word heard while it went on, or in what came before the
  // cut, or an answer to a question that waits): "say again", as a spoken-over press is; never a
  // command, since what came before the cut may be half of one ("un|mute"). The question still
  // waits for its answer until its time is up. Talk: nothing.
  void utterance_cut(const std::vector<int16_t>& audio, double start_t, double end_t, std::vector<VoiceEvent>& out,
                     double snr_db, const std::vector<int16_t>& noise) {
    timeout_check(end_t, start_t, out);
    const WakeHeard w = addressed ? addressed_by : wake_in(audio, noise, snr_db, seg.onset_frame());
    if (!w.heard) return;
    VoiceEvent e = prompt(end_t, start_t, "say again", "interrupted");
    e.heard = w.words;
    e.wake_confidence = w.confidence;
    out.push_back(e);
  }

  // The command the words give (after the wake word), and whether they hold a wake word.
  std::pair<bool, std::string> command_in(const std::vector<std::string>& words) const {
    const bool woke = settings.push_to_talk || words.size() > 1;  // a bare yes / no has no wake word
    const std::vector<std::string> cw(words.begin() + (settings.push_to_talk || !woke ? 0 : 1), words.end());
    return {woke, command_of(cw, vocab)};
  }

  // A quiet utterance is decoded as it is. A noisy one (under noisy_below_snr_db), with
  // `settings.denoise`, twice after noise suppression: with the noise spectrum of the pause before
  // it held fixed (steady noise), and tracked through it with a deeper gain floor (babble); each
  // measure is the lower of the two, and the two must hear the same command (`agree`).
  Decoded decode(const std::vector<int16_t>& raw, const std::vector<int16_t>& noise, double snr_db) {
    if (!settings.denoise || snr_db >= settings.noisy_below_snr_db) {
      // the wearer's enrolled model where there is one: it was adapted on their quiet speech
      Decoded d = decode_audio(raw, enrolled ? *enrolled : *decoder);
      d.snr_db = snr_db;
      d.enrolled = enrolled != nullptr;
      return d;
    }
    const detail::DenoiseSettings fixed = fixed_noise_filter();
    detail::DenoiseSettings tracked;
    tracked.track_noise = true;
    tracked.min_gain_db = -30;
    Decoded a = decode_audio(detail::denoise(raw, noise, fixed), *decoder);
    const Decoded b = decode_audio(detail::denoise(raw, noise, tracked), *decoder);
    a.snr_db = snr_db;
    a.second_heard = join(b.words);
    a.agree = !a.words.empty() && !b.words.empty() && command_in(a.words) == command_in(b.words);
    a.wake_conf = std::min(a.wake_conf, b.wake_conf);
    a.command_conf = std::min(a.command_conf, b.command_conf);
    a.margin = std::min(a.margin, b.margin);
    a.stray_s = std::max(a.stray_s, b.stray_s);
    if (debug) fmt::print(stderr, "voice debug: denoised twice: '{}' / '{}'{}\n", join(a.words), a.second_heard,
                          a.agree ? "" : " (disagree)");
    return a;
  }

  // The thresholds for this utterance: quiet or noisy.
  bool noisy(const Decoded& d) const { return d.snr_db < settings.noisy_below_snr_db; }
  double needed_margin(const Decoded& d) const {
    if (!noisy(d)) return settings.margin_threshold;
    return settings.push_to_talk ? settings.push_to_talk_noisy_margin_threshold : settings.noisy_margin_threshold;
  }
  double needed_wake(const Decoded& d) const { return noisy(d) ? settings.noisy_wake_threshold : settings.wake_threshold; }
  double needed_command(const Decoded& d) const {
    if (!noisy(d)) return settings.command_threshold;
    return settings.push_to_talk ? settings.push_to_talk_noisy_command_threshold : settings.noisy_command_threshold;
  }

  void timeout_check(double t, double utterance_start, std::vector<VoiceEvent>& out) {
    if (pending && utterance_start > pending->deadline && t > pending->deadline) {
      VoiceEvent e;
      e.t = pending->deadline;
      e.say = "cancelled";
      e.decision = "cancelled";
      pending.reset();
      out.push_back(e);
    }
  }

  // The talk button let go at t: what was said while it was held (cut to its speech), decoded.
  void press_released(double t, std::vector<VoiceEvent>& out) {
    PressAudio p = cut_to_speech(ptt_audio);
    if (p.speech.size() >= 20 * kFrame) return utterance(p.speech, ptt_start + p.offset_s, t, out, p.snr_db, p.before);
    // Nothing said. Half a second or more of digital silence (every sample within +-kDeadLevel; a
    // working microphone's own noise is far above it): the microphone is muted or dead. Said, so
    // that the wearer does not take it for words not understood, nor wait for an answer.
    if (ptt_audio.size() >= 50 * kFrame && digital_silence(ptt_audio.data(), ptt_audio.size()))
      out.push_back(prompt(t, ptt_start, "microphone silent", "no_sound"));
  }

  // The stream's own health, frame by frame: a run of digital silence, or sound again after it.
  void microphone_check(const int16_t* f, double t, std::vector<VoiceEvent>& out) {
    if (digital_silence(f, kFrame)) {
      if (dead_since < 0) dead_since = t;
      sound_since = -1;
    } else {
      if (sound_since < 0) sound_since = t;
      dead_since = -1;
    }
    const double frame_end = t + 1.0 / 100;
    if (!microphone_silent && dead_since >= 0 && frame_end - dead_since >= kSilentMicrophoneS - 1e-9) {
      microphone_silent = true;
      out.push_back(prompt(t, dead_since, "microphone silent", "microphone_silent"));
    } else if (microphone_silent && sound_since >= 0 && frame_end - sound_since >= kMicrophoneBackS - 1e-9) {
      microphone_silent = false;
      out.push_back(prompt(t, sound_since, "microphone back", "microphone_back"));
    }
  }

  static bool digital_silence(const int16_t* x, size_t n) {
    return std::all_of(x, x + n, [](int16_t v) { return std::abs(v) <= kDeadLevel; });
  }

  // Words alone (no command) at t: a press answered, or the microphone's state.
  static VoiceEvent prompt(double t, double start, const char* say, const char* decision) {
    VoiceEvent e;
    e.t = t;
    e.start = start;
    e.say = say;
    e.decision = decision;
    return e;
  }

  // The talk button let go at t after the system spoke over what was said: asked again.
  void press_interrupted(double t, std::vector<VoiceEvent>& out) const {
    out.push_back(prompt(t, ptt_start, "say again", "interrupted"));  // by the system's own speech
  }

  // The talk button held past push_to_talk_max_s at t (stuck, or held by the grip): said once.
  void press_too_long(double t, std::vector<VoiceEvent>& out) const {
    out.push_back(prompt(t, ptt_held_since, "talk button held too long", "too_long"));
  }

  // `snr_db`: the segmenter's or the press's estimate, or < 0 to estimate it from the utterance alone.
  void utterance(const std::vector<int16_t>& audio, double start_t, double end_t, std::vector<VoiceEvent>& out,
                 double snr_db = -1, const std::vector<int16_t>& noise = {}) {
    timeout_check(end_t, start_t, out);
    Decoded d = decode(audio, noise, snr_db >= 0 ? snr_db : utterance_snr_db(audio));
    if (d.words.empty()) return;
    VoiceEvent e;
    e.t = end_t;
    e.start = start_t;
    e.heard = join(d.words);
    e.wake_confidence = d.wake_conf;
    e.command_confidence = d.command_conf;
    e.margin = d.margin;
    e.snr_db = d.snr_db;
    e.words = d.path;
    e.second_heard = d.second_heard;
    e.enrolled = d.enrolled;
    e.stray_speech_s = d.stray_s;
    const auto [woke, command] = command_in(d.words);
    e.decision = "ignored";
    // talk with the words in it ("the navigator on the ship checked the map"): speech the path could
    // only take as silence or noise; not addressed to us
    const bool talk = d.stray_s >= settings.stray_speech_s;
    if (!woke) {  // a bare answer: only to a pending question, only when clear
      if (pending && !talk && d.agree && d.command_conf >= needed_command(d) && d.margin >= needed_margin(d) &&
          start_t <= pending->deadline)
        answer(command, e);
      out.push_back(e);
      return;
    }
    if ((!settings.push_to_talk && d.wake_conf < needed_wake(d)) || talk) {  // not addressed to us
      out.push_back(e);
      return;
    }
    if (command.empty() || !d.agree || d.command_conf < needed_command(d) || d.margin < needed_margin(d)) {
      e.say = "say again";
      e.decision = "say_again";
      out.push_back(e);
      return;
    }
    if (command == "yes" || command == "no") {
      if (pending && start_t <= pending->deadline) answer(command, e);
      else e.say = "nothing to confirm", e.decision = "say_again";
      out.push_back(e);
      return;
    }
    if (pending) {  // another command replaces the question
      VoiceEvent c;
      c.t = end_t;
      c.say = "cancelled";
      c.decision = "cancelled";
      out.push_back(c);
      pending.reset();
    }
    const std::string question = settings.confirm ? confirmation_question(command) : "";
    if (!question.empty()) {
      pending = Pending{command, end_t + settings.confirm_timeout_s};
      e.say = question;
      e.asked = command;
      e.decision = "confirm";
    } else {
      e.command = command;
      e.decision = "command";
    }
    out.push_back(e);
  }

  void answer(const std::string& yes_no, VoiceEvent& e) {
    if (yes_no == "yes") {
      e.command = pending->command;
      e.decision = "command";
    } else {
      e.say = "cancelled";
      e.decision = "cancelled";
    }
    pending.reset();
  }

  std::vector<VoiceEvent> feed(const int16_t* x, size_t n, double t0, const std::function<bool(double)>& ignore) {
    std::vector<VoiceEvent> out;
    if (carry.empty()) carry_t = t0;
    carry.insert(carry.end(), x, x + n);
    size_t i = 0;
    for (; i + kFrame <= carry.size(); i += kFrame) {
      const double t = carry_t + static_cast<double>(i) / kRate;
      if (ignore && ignore(t)) speaking_until = t + kEchoMargin;
      const bool ignored = t < speaking_until;
      const int16_t* f = carry.data() + i;
      microphone_check(f, t, out);
      if (settings.push_to_talk) {
        const bool pressed = ptt.load() || (talk_source && talk_source(t));
        if (pressed && !ptt_held) ptt_held_since = t;
        ptt_held = pressed;
        if (pressed && t - ptt_held_since >= settings.push_to_talk_max_s) {
          // Not a command: a stuck button would keep the audio growing and the system's sentences
          // waiting (Feedback::set_listening stops waiting at the same time). Said once; nothing is
          // listened to until it is let go.
          if (!ptt_too_long) press_too_long(t, out);
          ptt_too_long = true;
          ptt_active = ptt_spoiled = false;
          ptt_audio.clear();
        } else if (pressed && ignored) {
          // The system speaks over the press. Before any speech in it: the press starts again when
          // the system is done. After some: the rest of the press is not listened to and its
          // release gets "say again" (what follows alone could be another command: "un|mute").
          if (ptt_active && !ptt_spoiled) {
            if (cut_to_speech(ptt_audio).speech.size() >= 20 * kFrame) ptt_spoiled = true;
            else ptt_active = false, ptt_audio.clear();
          }
        } else if (pressed) {
          if (!ptt_active) ptt_active = true, ptt_spoiled = false, ptt_audio.clear(), ptt_start = t;
          if (!ptt_spoiled) ptt_audio.insert(ptt_audio.end(), f, f + kFrame);
        } else {
          ptt_too_long = false;
          if (ptt_active) {
            if (ptt_spoiled) {
              press_interrupted(t, out);
            } else if (ptt_audio.size() >= 20 * kFrame) {
              press_released(t, out);
            }
            ptt_active = ptt_spoiled = false;
            ptt_audio.clear();
          }
        }
      } else {
        if (seg.frame(f, t, ignored)) {
          if (seg.cut()) utterance_cut(seg.take(), seg.start_t(), seg.end_t(), out, seg.snr_db(), seg.noise());
          else utterance(seg.take(), seg.start_t(), seg.end_t(), out, seg.snr_db(), seg.noise());
        }
        if (seg.in_speech()) listen_for_wake(t, out);
        else utterance_over();  // ended, cut or dropped: no longer addressed
      }
      if (!seg.in_speech() && !ptt_active) timeout_check(t, t, out);
    }
    carry.erase(carry.begin(), carry.begin() + i);
    carry_t += static_cast<double>(i) / kRate;
    return out;
  }

  std::vector<VoiceEvent> finish(double t) {
    std::vector<VoiceEvent> out;
    if (settings.push_to_talk) {
      if (ptt_active && ptt_spoiled) {
        press_interrupted(t, out);
      } else if (ptt_active && ptt_audio.size() >= 20 * kFrame) {
        press_released(t, out);
      }
      ptt_active = false;
    } else if (seg.flush(t)) {
      utterance(seg.take(), seg.start_t(), seg.end_t(), out, seg.snr_db(), seg.noise());
    }
    utterance_over();
    if (pending) {
      VoiceEvent e;
      e.t = std::max(t, pending->deadline);
      e.say = "cancelled";
      e.decision = "cancelled";
      pending.reset();
      out.push_back(e);
    }
    carry.clear();  // less than a frame: a stream opened again starts afresh
    return out;
  }

  static constexpr double kEchoMargin = 0.3;  // room echo after the system's speech
  // An utterance's length (with its 0.25 s lead-in) at which the wake word is looked for while it
  // goes on: "navigator" takes 0.5-0.7 s at 130-170 words a minute.
  static constexpr std::array<double, 3> kWakeCheckS = {0.9, 1.2, 1.5};
  // The wake word starts at most this many frames after the speech's onset: a word before it
  // ("the", 0.1 s and more) is not let through.
  static constexpr int kWakeLateFrames = 8;
  // Digital silence: every sample within +-kDeadLevel (a working microphone's own noise is far above
  // it). kSilentMicrophoneS of it on end, in either mode, and the microphone is muted or dead: said
  // once ("microphone silent"), and "microphone back" after kMicrophoneBackS of sound.
  static constexpr int kDeadLevel = 2;
  static constexpr double kSilentMicrophoneS = 10.0, kMicrophoneBackS = 0.5;
};

VoiceRecognizer::VoiceRecognizer(const VoiceSettings& settings) : impl_(std::make_unique<Impl>(settings)) {}
VoiceRecognizer::~VoiceRecognizer() = default;
// A decode that fails (a t4t::Error from pocketsphinx) must not leave an utterance addressed: the
// sentences would wait for good.
std::vector<VoiceEvent> VoiceRecognizer::feed(const int16_t* samples, size_t n, double t0,
                                              const std::function<bool(double)>& ignore) {
  try {
    return impl_->feed(samples, n, t0, ignore);
  } catch (...) {
    impl_->utterance_over();
    throw;
  }
}
std::vector<VoiceEvent> VoiceRecognizer::finish(double t) {
  try {
    return impl_->finish(t);
  } catch (...) {
    impl_->utterance_over();
    throw;
  }
}
void VoiceRecognizer::set_push_to_talk(bool pressed) { impl_->ptt = pressed; }
void VoiceRecognizer::set_talk_source(std::function<bool(double t)> held) { impl_->talk_source = std::move(held); }
std::string VoiceRecognizer::dictionary() const { return impl_->dict; }
std::string VoiceRecognizer::grammar() const { return impl_->grammar; }
bool VoiceRecognizer::addressed() const { return impl_->addressed.load(); }

namespace {

// A recording at another rate or with more channels is converted (16 kHz mono is the model's), with a
// word on stderr; below 16 kHz the model misses the sound above half the rate.
Pcm read_voice_wav(const std::string& path) {
  Pcm pcm = read_wav(path);
  if (pcm.sample_rate == kRate && pcm.channels == 1) return pcm;
  spdlog::warn("voice: '{}' is {} Hz with {} channel(s): converted to 16 kHz mono{}", path, pcm.sample_rate,
               pcm.channels,
               pcm.sample_rate < kRate
                   ? fmt::format(" (it has no sound above {} Hz, which the 16 kHz model listens to: expect "
                                 "poorer recognition)",
                                 pcm.sample_rate / 2)
                   : "");
  return resample_mono(pcm, kRate);
}

// The thread, the queue and the prompts around a recogniser; subclasses give the samples.
class StreamVoiceInput : public VoiceInput {
 public:
  StreamVoiceInput(const VoiceSettings& s, std::string what) : settings_(s), what_(std::move(what)), rec_(s) {}
  ~StreamVoiceInput() override { stop(); }

  void start(CommandQueue& queue, ControlClock clock) override {
    stop();
    stopping_ = false;
    queue_ = &queue;
    clock_ = std::move(clock);
    thread_ = std::thread([this] { run(); });
  }
  void stop() override {
    stopping_ = true;
    interrupt();
    if (thread_.joinable()) thread_.join();
  }
  std::string describe() const override {
    return fmt::format("voice from {} ({})", what_,
                       settings_.push_to_talk ? "push-to-talk" : "wake word '" + settings_.wake_word + "'");
  }
  void set_push_to_talk(bool pressed) override { rec_.set_push_to_talk(pressed); }
  bool addressed() const override { return rec_.addressed() || handing_over_; }
  void set_system_speaking(std::function<bool(double)> speaking) override {
    std::lock_guard<std::mutex> lock(mu_);
    speaking_ = std::move(speaking);
  }
  void set_event_callback(std::function<void(const VoiceEvent&)> callback) override {
    std::lock_guard<std::mutex> lock(mu_);
    callback_ = std::move(callback);
  }

 protected:
  // Opens the stream on the input's thread; throws t4t::Error when it cannot.
  virtual void open() {}
  // Up to `max` samples, blocking; 0 at the end of the stream (or after interrupt()).
  virtual size_t read(int16_t* buf, size_t max) = 0;
  // Why the stream ended, when it was not asked to ("" for the end of a file).
  virtual std::string end_reason() { return ""; }
  virtual void interrupt() {}
  // Whether the samples are paced against the clock (a file in real time).
  virtual bool paced() const { return false; }
  // Samples are stamped with this clock (a live stream) or with the audio time (a file as fast as it decodes).
  virtual bool stamp_with_clock() const { return true; }
  // Whether the stream is opened again after it ends or fails (a microphone unplugged and back).
  virtual bool reopens() const { return false; }

  std::atomic<bool> stopping_{false};
  VoiceSettings settings_;

 private:
  void emit(const std::vector<VoiceEvent>& events) {
    std::function<void(const VoiceEvent&)> cb;
    {
      std::lock_guard<std::mutex> lock(mu_);
      cb = callback_;
    }
    for (const auto& e : events) {
      if (cb) cb(e);
      if (e.decision == "microphone_silent" || e.decision == "microphone_back")
        queue_->set_input_fault("voice", InputFault::microphone_silent, e.decision == "microphone_silent");
      const double t = stamp_with_clock() ? clock_() : e.t;
      if (!e.command.empty()) queue_->push(ControlCommand{t, e.command, "voice", ""});
      if (!e.say.empty()) queue_->push(ControlCommand{t, "", "voice", e.say});
      if (!e.command.empty() || !e.say.empty())
        spdlog::info("voice: heard '{}' (wake {:.2f}, command {:.2f}): {}{}", e.heard, e.wake_confidence,
                     e.command_confidence, e.decision, e.command.empty() ? "" : " '" + e.command + "'");
    }
  }

  // Reads the stream into the recogniser until it ends. A live stream (reopens()) that ends or fails
  // is said once ("voice control lost", an input fault) and opened again every kReopenS; when
  // samples come again, "voice control back". A file ends once.
  void run() {
    // push-to-talk: the talk button (an input device's button mapped to "talk") through the queue,
    // at each 10 ms frame's time
    if (settings_.push_to_talk) rec_.set_talk_source([this](double t) { return queue_->talk_held_at(t); });
    auto speaking = [this](double t) {
      std::lock_guard<std::mutex> lock(mu_);
      return speaking_ && speaking_(t);
    };
    std::vector<int16_t> buf(kRate / 10);
    bool lost = false;
    double audio_end = clock_();  // the stream's audio time so far: a reopened stream starts after it
    auto report_lost = [&](const std::string& why) {
      spdlog::error("voice: {}: {}", what_, why);
      if (lost) return;
      lost = true;
      queue_->set_input_fault("voice", InputFault::voice_lost, true);
      queue_->push(ControlCommand{clock_(), "", "voice", "voice control lost"});
    };
    while (!stopping_) {
      const double t_start = std::max(clock_(), audio_end);
      uint64_t n_total = 0;
      try {
        open();
        while (!stopping_) {
          const size_t k = read(buf.data(), buf.size());
          if (k == 0) break;
          if (lost) {
            lost = false;
            spdlog::info("voice: {} is back", what_);
            queue_->set_input_fault("voice", InputFault::voice_lost, false);
            queue_->push(ControlCommand{clock_(), "", "voice", "voice control back"});
          }
          if (paced()) {  // sample n no earlier than start + n / 16000
            const double due = t_start + static_cast<double>(n_total + k) / kRate;
            while (!stopping_) {
              const double wait = due - clock_();
              if (wait <= 0) break;
              std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 0.05)));
            }
            if (stopping_) break;
          }
          // an utterance addressed to us stays so until its command or prompt is in the queue
          HandOver hand_over(handing_over_, rec_.addressed());
          emit(rec_.feed(buf.data(), k, t_start + static_cast<double>(n_total) / kRate, speaking));
          n_total += k;
        }
        audio_end = t_start + static_cast<double>(n_total) / kRate;
        if (stopping_) break;
        {
          HandOver hand_over(handing_over_, rec_.addressed());
          emit(rec_.finish(audio_end));
        }
        const std::string why = end_reason();
        if (!why.empty()) report_lost("ended: " + why);
      } catch (const std::exception& ex) {
        report_lost(ex.what());
      }
      if (!reopens()) break;
      for (double waited = 0; waited < kReopenS && !stopping_; waited += 0.05)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  static constexpr double kReopenS = 2.0;
  std::atomic<bool> handing_over_{false};  // the decision of an addressed utterance, on its way to the queue
  // handing_over_ set for a scope, and cleared on leaving it however it is left (a failed decode)
  struct HandOver {
    HandOver(std::atomic<bool>& flag, bool on) : flag_(flag) { flag_ = on; }
    ~HandOver() { flag_ = false; }
    HandOver(const HandOver&) = delete;
    HandOver& operator=(const HandOver&) = delete;
    std::atomic<bool>& flag_;
  };

  std::string what_;
  VoiceRecognizer rec_;
  CommandQueue* queue_ = nullptr;
  ControlClock clock_;
  std::thread thread_;
  std::mutex mu_;
  std::function<bool(double)> speaking_;
  std::function<void(const VoiceEvent&)> callback_;
};

class WavVoiceInput : public StreamVoiceInput {
 public:
  WavVoiceInput(const std::string& path, const VoiceSettings& s)
      : StreamVoiceInput(s, "'" + path + "'"), pcm_(read_voice_wav(path)) {}

 protected:
  void open() override { pos_ = 0; }
  size_t read(int16_t* buf, size_t max) override {
    const size_t k = std::min(max, pcm_.samples.size() - pos_);
    std::copy_n(pcm_.samples.data() + pos_, k, buf);
    pos_ += k;
    return k;
  }
  bool paced() const override { return settings_.real_time; }
  bool stamp_with_clock() const override { return settings_.real_time; }

 private:
  Pcm pcm_;
  size_t pos_ = 0;
};

// The microphone through `arecord` (alsa-utils) as a child process writing raw samples to a pipe.
class AlsaVoiceInput : public StreamVoiceInput {
 public:
  AlsaVoiceInput(const std::string& device, const VoiceSettings& s)
      : StreamVoiceInput(s, device.empty() ? "the default microphone" : "microphone '" + device + "'"),
        device_(device) {
    check(detail::program_on_path("arecord"),
          "voice: the microphone needs arecord (apt-get install alsa-utils), or give a WAV file");
  }
  ~AlsaVoiceInput() override {
    stop();
    reap();
  }

 protected:
  void open() override {
    std::vector<std::string> argv = {"arecord", "-q", "-f", "S16_LE", "-r", "16000", "-c", "1", "-t", "raw"};
    if (!device_.empty()) argv.insert(argv.begin() + 1, {"-D", device_});
    int out[2], err[2];
    check(::pipe(out) == 0 && ::pipe(err) == 0, std::string("voice: cannot create a pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    posix_spawn_file_actions_addclose(&actions, err[0]);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, "arecord", &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(out[1]);
    ::close(err[1]);
    if (rc != 0) {
      ::close(out[0]);
      ::close(err[0]);
      throw Error(std::string("voice: cannot run arecord: ") + std::strerror(rc));
    }
    pid_ = pid;
    fd_ = out[0];
    err_fd_ = err[0];
  }
  size_t read(int16_t* buf, size_t max) override {
    if (fd_ < 0) return 0;
    size_t got = 0;  // whole samples only
    auto* bytes = reinterpret_cast<char*>(buf);
    while (got < 2 * max) {
      const ssize_t r = ::read(fd_, bytes + got, 2 * max - got);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      got += static_cast<size_t>(r);
      if (got % 2 == 0) break;
    }
    return got / 2;
  }
  std::string end_reason() override {
    const int status = reap();
    std::string err;
    if (err_fd_ >= 0) {
      char b[512];
      for (ssize_t r; (r = ::read(err_fd_, b, sizeof b)) > 0;) err.append(b, static_cast<size_t>(r));
    }
    close_pipes();  // opened again by the next open()
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    return fmt::format("arecord stopped (status {}){}{}", status, err.empty() ? "" : ": ", err);
  }
  bool reopens() const override { return true; }
  void interrupt() override {
    if (pid_ > 0) ::kill(pid_, SIGTERM);
  }

 private:
  int reap() {
    int status = 0;
    if (pid_ > 0) {
      ::waitpid(pid_, &status, 0);
      pid_ = 0;
    }
    if (stopping_) close_pipes();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  void close_pipes() {
    for (int* fd : {&fd_, &err_fd_})
      if (*fd >= 0) ::close(*fd), *fd = -1;
  }
  std::string device_;
  pid_t pid_ = 0;
  int fd_ = -1, err_fd_ = -1;
};

}  // namespace

std::unique_ptr<VoiceInput> make_voice_input(const std::string& spec, const VoiceSettings& settings) {
  if (!voice_available())
    throw Error("voice input needs pocketsphinx: install libpocketsphinx-dev and pocketsphinx-en-us "
                "(scripts/install_deps.sh) and rebuild");
  if (spec == "alsa") return std::make_unique<AlsaVoiceInput>("", settings);
  if (spec.rfind("alsa:", 0) == 0) return std::make_unique<AlsaVoiceInput>(spec.substr(5), settings);
  const std::string ext = std::filesystem::path(spec).extension().string();
  if (ext == ".wav" || ext == ".WAV") return std::make_unique<WavVoiceInput>(spec, settings);
  throw Error("voice input '" + spec + "': expected FILE.wav (a recording; converted to 16 kHz mono), alsa or alsa:DEVICE");
}

std::vector<VoiceEvent> listen_wav(const std::string& path, const VoiceSettings& settings,
                                   const std::vector<std::pair<double, double>>& presses) {
  const Pcm pcm = read_voice_wav(path);
  VoiceRecognizer rec(settings);
  std::vector<std::pair<double, double>> merged;  // the presses in time order, overlapping ones merged
  if (settings.push_to_talk) {
    std::vector<std::pair<double, double>> held(presses.begin(), presses.end());
    std::sort(held.begin(), held.end());
    for (const auto& p : held) {
      if (!merged.empty() && p.first <= merged.back().second) merged.back().second = std::max(merged.back().second, p.second);
      else merged.push_back(p);
    }
    // a lookup a frame is a binary search
    if (merged.empty()) rec.set_push_to_talk(true);  // the whole recording, said with the button held
    else
      rec.set_talk_source([&merged](double t) {
        auto it = std::upper_bound(merged.begin(), merged.end(), std::make_pair(t, std::numeric_limits<double>::infinity()));
        return it != merged.begin() && t < std::prev(it)->second;
      });
  }
  std::vector<VoiceEvent> out;
  const size_t chunk = kRate / 10;
  for (size_t i = 0; i < pcm.samples.size(); i += chunk) {
    const size_t k = std::min(chunk, pcm.samples.size() - i);
    auto e = rec.feed(pcm.samples.data() + i, k, static_cast<double>(i) / kRate);
    out.insert(out.end(), e.begin(), e.end());
  }
  auto e = rec.finish(static_cast<double>(pcm.samples.size()) / kRate);
  out.insert(out.end(), e.begin(), e.end());
  return out;
}

bool voice_available() {
#ifdef T4T_HAVE_POCKETSPHINX
  return true;
#else
  return false;
#endif
}

}  // namespace t4t
