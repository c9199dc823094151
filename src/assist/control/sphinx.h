#pragma once
// The pocketsphinx decoder behind the voice input (internal). Its own translation unit: sphinxbase's
// int64 typedef clashes with OpenCV's, so no OpenCV header may meet pocketsphinx.h.
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace t4t::detail {

class SphinxDecoder {
 public:
  // hmm: the acoustic model directory; dict: a dictionary file; grammar: JSGF text (search
  // "commands"); phone_lm: the phone language model (search "phones", a free phone loop).
  // Throws t4t::Error when pocketsphinx is not built in or rejects any of them.
  // `answer`: JSGF of the search "answer" (while a question waits), or "". `args`: more
  // pocketsphinx options ("-lw", "2", ...).
  SphinxDecoder(const std::string& hmm, const std::string& dict, const std::string& grammar, const std::string& answer,
                const std::string& phone_lm, const std::vector<std::string>& args);
  ~SphinxDecoder();
  SphinxDecoder(const SphinxDecoder&) = delete;
  SphinxDecoder& operator=(const SphinxDecoder&) = delete;

  struct Seg {
    std::string word;  // "<sil>", "[NOISE]", "chair", "on(2)", or a phone "AH"
    int sf = 0, ef = 0;  // frames, inclusive (10 ms)
    double ascr = 0;     // acoustic log-likelihood, natural log
  };
  // Decodes one whole utterance with the search "commands" or "phones" (or one added with
  // add_grammar); `hyp`: the words, `score`: the best path's log-likelihood (natural log).
  std::vector<Seg> decode(const std::string& search, const std::vector<int16_t>& audio, std::string* hyp,
                          double* score = nullptr);
  // Another JSGF search for the grammar decoder; throws t4t::Error when pocketsphinx rejects it.
  void add_grammar(const std::string& name, const std::string& jsgf);
  bool has_grammar(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace t4t::detail
