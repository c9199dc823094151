# The demo model's stage 68, a try (issue 42): stage 67 continued on views of the wide appearance (t4t sim dataset
# --appearance wide: materials, lamps, white balance, exposure, noise and blur re-drawn over a wider range), with
# stage 67's corruption augmentation: 2000 close-ups of seed 551, 600 room views of seed 553 at 192x256, 1200 general
# views of seed 552 (the validation views of stage 66, standard appearance).
#   t4t sim dataset --format trans10k     --out data/t10k_w68     --train 2000 --val 0 --test 0 --size 256x256 --seed 551 --appearance wide
#   t4t sim dataset --format trans10k     --out data/t10k_wroom68 --train 600  --val 0 --test 0 --size 192x256 --seed 553 --room-views 1 --appearance wide
#   t4t sim dataset --format stanford2d3d --out data/s2d_w68      --train 1200 --val 0 --test 0 --size 256x256 --seed 552 --appearance wide
#   data/t10k_mix68: t10k_w68 and t10k_wroom68 (train), stage 66's validation sets (hard links)
#   data/s2d_mix68: data/s2d_w68's areas with data/s2d24b/area_5a
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage68.yaml --data-root data/t10k_mix68 --data-root2 data/s2d_mix68 \
#             --init runs/demo67/final.pth --drop-path 0 --out runs/demo68
# (1 epoch = 325 iterations)
_BASE_: pvtv2_b1_dual_sim_stage67.yaml
SEED: 68
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo68'
