# The demo model's stage 67, a try (issue 42): stage 66 continued (its final.pth, not shipped) at a lower learning rate,
# two passes over images stage 66 did not see (1200 close-ups of seed 541, the 1309 close-ups of seed 531 rendered for
# stage 66's first mix, all 800 room views of seed 533) and 1000 new general views of seed 542, with the corruptions the
# robustness bar found weakest (noise, fog, contrast) drawn twice as often as the others.
#   t4t sim dataset --format trans10k     --out data/t10k_c67 --train 1200 --val 0 --test 0 --size 256x256 --seed 541
#   t4t sim dataset --format stanford2d3d --out data/s2d67    --train 1000 --val 0 --test 0 --size 256x256 --seed 542
#   data/t10k_mix67: t10k_c67, t10k_c66 (seed 531), t10k_room66 (train), stage 66's validation sets (hard links)
#   data/s2d_mix67: data/s2d67's areas with data/s2d24b/area_5a
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage67.yaml --data-root data/t10k_mix67 --data-root2 data/s2d_mix67 \
#             --init runs/demo66/final.pth --drop-path 0 --out runs/demo67
# (1 epoch = 413 iterations). Then its weights are averaged with the shipped ones (the recipe's way: every shipped
# model since stage 27 is an average), see docs/robustness.md.
_BASE_: pvtv2_b1_dual_sim_stage66.yaml
SEED: 67
TRAIN:
    EPOCHS: 2
    MODEL_SAVE_DIR: 'runs/demo67'
SOLVER:
    LR: 3e-05
AUG:
    CORRUPT_NAMES: [gaussian_noise, gaussian_noise, shot_noise, shot_noise, impulse_noise, impulse_noise,
                    defocus_blur, motion_blur, gaussian_blur, fog, fog, glare, low_light, jpeg, pixelate,
                    contrast, contrast, brightness, saturation, color_cast]
