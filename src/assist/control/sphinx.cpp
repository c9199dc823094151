#include "assist/control/sphinx.h"

#include "t4t/core/error.h"

#include <set>
#include <string>
#include <vector>

#ifdef T4T_HAVE_POCKETSPHINX
#include <pocketsphinx.h>
#include <sphinxbase/fsg_model.h>
#include <sphinxbase/genrand.h>
#include <sphinxbase/jsgf.h>
#endif

namespace t4t::detail {
namespace {
constexpr int kDitherSeed = 1;
}  // namespace

struct SphinxDecoder::Impl {
  std::set<std::string> searches;  // added with add_grammar
#ifdef T4T_HAVE_POCKETSPHINX
  // Two decoders: the grammar searches with `args` (wide beams are cheap on a small grammar), the
  // phone loop with the default beams (wide ones would cost seconds per utterance).
  ps_decoder_t* grammar = nullptr;
  ps_decoder_t* phones = nullptr;

  static ps_decoder_t* init(const std::string& hmm, const std::string& dict, const std::vector<std::string>& args) {
    // Whole utterances (the voice input segments them): no silence removal, CMN per utterance,
    // dither (digital silence would give log(0) features).
    std::vector<std::string> argv = {"t4t",     "-hmm", hmm,       "-dict",  dict,     "-logfn", "/dev/null",
                                     "-remove_silence", "no", "-cmn", "batch", "-dither", "yes", "-seed",
                                     std::to_string(kDitherSeed)};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    cmd_ln_t* config = cmd_ln_parse_r(nullptr, ps_args(), static_cast<int32>(c.size()), c.data(), FALSE);
    std::string joined;
    for (const auto& a : args) joined += " " + a;
    check(config != nullptr, "voice: pocketsphinx rejected its options:" + joined);
    ps_decoder_t* ps = ps_init(config);
    cmd_ln_free_r(config);
    check(ps != nullptr, "voice: pocketsphinx could not load the model in '" + hmm + "'");
    return ps;
  }

  // ps_set_jsgf_string as pocketsphinx does it since cmusphinx/pocketsphinx#66: Debian's
  // 0.8+5prealpha never frees the parsed grammar (about 29 KB a grammar, for every grammar set).
  static void set_jsgf(ps_decoder_t* ps, const std::string& name, const std::string& text) {
    jsgf_t* jsgf = jsgf_parse_string(text.c_str(), nullptr);
    check(jsgf != nullptr, "voice: pocketsphinx rejected the grammar:\n" + text);
    jsgf_rule_t* rule = jsgf_get_public_rule(jsgf);
    fsg_model_t* fsg = rule ? jsgf_build_fsg(jsgf, rule, ps_get_logmath(ps),
                                             static_cast<float32>(cmd_ln_float32_r(ps_get_config(ps), "-lw")))
                            : nullptr;
    const int set = fsg ? ps_set_fsg(ps, name.c_str(), fsg) : -1;
    if (fsg) fsg_model_free(fsg);  // the search holds its own reference
    jsgf_grammar_free(jsgf);
    check(set == 0, "voice: pocketsphinx rejected the grammar (no public rule, or no search made of it):\n" + text);
  }
#endif
};

SphinxDecoder::SphinxDecoder(const std::string& hmm, const std::string& dict, const std::string& grammar,
                             const std::string& answer, const std::string& phone_lm, const std::vector<std::string>& args)
    : impl_(std::make_unique<Impl>()) {
#ifndef T4T_HAVE_POCKETSPHINX
  throw Error("voice input needs pocketsphinx: install libpocketsphinx-dev and pocketsphinx-en-us "
              "(scripts/install_deps.sh) and rebuild");
#else
  // Wide beams: a voice far from the model's speakers (or noise) otherwise loses every path through
  // the grammar before its end.
  std::vector<std::string> grammar_args = {"-beam", "1e-100", "-pbeam", "1e-100", "-wbeam", "1e-80"};
  grammar_args.insert(grammar_args.end(), args.begin(), args.end());
  impl_->grammar = Impl::init(hmm, dict, grammar_args);
  // Context-independent phones: a triphone loop costs several seconds per second of speech.
  impl_->phones = Impl::init(hmm, dict, {"-allphone_ci", "yes"});
  Impl::set_jsgf(impl_->grammar, "commands", grammar);
  if (!answer.empty()) Impl::set_jsgf(impl_->grammar, "answer", answer);
  check(ps_set_allphone_file(impl_->phones, "phones", phone_lm.c_str()) == 0,
        "voice: cannot load the phone model '" + phone_lm + "'");
  ps_set_search(impl_->phones, "phones");
#endif
}

SphinxDecoder::~SphinxDecoder() {
#ifdef T4T_HAVE_POCKETSPHINX
  if (impl_->grammar) ps_free(impl_->grammar);
  if (impl_->phones) ps_free(impl_->phones);
#endif
}

void SphinxDecoder::add_grammar(const std::string& name, const std::string& jsgf) {
#ifdef T4T_HAVE_POCKETSPHINX
  Impl::set_jsgf(impl_->grammar, name, jsgf);
  impl_->searches.insert(name);
#else
  (void)name, (void)jsgf;
#endif
}

bool SphinxDecoder::has_grammar(const std::string& name) const { return impl_->searches.count(name) > 0; }

std::vector<SphinxDecoder::Seg> SphinxDecoder::decode(const std::string& search, const std::vector<int16_t>& audio,
                                                      std::string* hyp, double* score_out) {
  std::vector<Seg> segs;
#ifdef T4T_HAVE_POCKETSPHINX
  const bool phones = search == "phones";
  ps_decoder_t* ps = phones ? impl_->phones : impl_->grammar;
  if (!phones) check(ps_set_search(ps, search.c_str()) == 0, "voice: no search '" + search + "'");
  // Each decode stands alone: the dither's random numbers (sphinxbase's one generator, which every
  // decoder shares) start afresh, and so do the front end's noise statistics (a new stream). Else
  // a decision hangs on everything decoded before it: a search more changed 1-3% of them.
  genrand_seed(kDitherSeed);
  ps_start_stream(ps);
  ps_start_utt(ps);
  ps_process_raw(ps, audio.data(), audio.size(), FALSE, TRUE);
  ps_end_utt(ps);
  int32 score = 0;
  const char* h = ps_get_hyp(ps, &score);
  if (hyp) *hyp = h ? h : "";
  logmath_t* lmath = ps_get_logmath(ps);
  if (score_out) *score_out = h ? logmath_log_to_ln(lmath, score) * 1024.0 : -1e30;
  for (ps_seg_t* it = ps_seg_iter(ps); it; it = ps_seg_next(it)) {
    Seg s;
    s.word = ps_seg_word(it);
    ps_seg_frames(it, &s.sf, &s.ef);
    int32 ascr = 0, lscr = 0, lback = 0;
    ps_seg_prob(it, &ascr, &lscr, &lback);
    // Acoustic scores come shifted right by 10 bits (SENSCR_SHIFT): back to natural log.
    s.ascr = logmath_log_to_ln(lmath, ascr) * 1024.0;
    segs.push_back(s);
  }
#else
  (void)search, (void)audio, (void)hyp, (void)score_out;
#endif
  return segs;
}

}  // namespace t4t::detail
