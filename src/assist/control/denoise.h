#pragma once
// Noise suppression before the recogniser (internal to the voice input): a short-time spectral
// log-MMSE estimator (Ephraim and Malah 1985) with the decision-directed a priori SNR, and the noise
// spectrum tracked by speech presence probability (Gerkmann and Hendriks 2012), started from audio
// known to hold no speech (the pause before an utterance) or, without it, from the utterance's
// quietest frames. 16 kHz mono; 32 ms frames, 16 ms hop, Hann window, overlap-add.
#include <cstdint>
#include <string>
#include <vector>

namespace t4t::detail {

struct DenoiseSettings {
  double smoothing = 0.98;      // the decision-directed a priori SNR's weight of the last frame (0..1)
  double min_prior_snr_db = -25;  // floor of the a priori SNR
  double min_gain_db = -20;     // floor of the spectral gain (a deeper one leaves "musical" noise)
  bool track_noise = true;      // follow the noise spectrum through the utterance (babble, a passing car)
};

// Throws t4t::Error naming the field when a setting is out of range.
void check_denoise_settings(const DenoiseSettings& s, const std::string& where);

// `audio` with its noise suppressed (the same length); `noise`: samples just before it that hold no
// speech (may be empty). Never throws on any input: too short audio comes back unchanged.
std::vector<int16_t> denoise(const std::vector<int16_t>& audio, const std::vector<int16_t>& noise,
                             const DenoiseSettings& settings = {});

}  // namespace t4t::detail
