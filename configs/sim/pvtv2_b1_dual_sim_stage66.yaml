# The demo model's stage 66, a try (issue 42, robustness to camera corruptions): the shipped stage 65 continued (its
# float16 weights) with photometric and corruption augmentation, without the encoder's stochastic depth, one pass over
# new images in stage 24's mix, shortened to fit one session on a shared machine: 1900 close-ups of seed 534, 500 room
# views of seed 533 at 192x256, 1000 general views of seed 532 (the general validation views of seed 12 as before).
# Half the training images get one corruption of the benchmark suite (t4t/data/corrupt.h) at a severity drawn from
# 1..5, every image a mild colour jitter (docs/robustness.md).
#   t4t sim dataset --format trans10k --out data/t10k_c66b   --train 1900 --val 100 --test 0 --size 256x256 --seed 534
#   t4t sim dataset --format trans10k --out data/t10k_room66 --train 800  --val 50  --test 0 --size 192x256 --seed 533 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d66   --train 1000 --val 0   --test 0 --size 256x256 --seed 532
#   t4t sim dataset --format stanford2d3d --out data/s2d24b  --train 0    --val 100 --test 0 --size 256x256 --seed 12
#   data/t10k_mix66s: the 1900 close-ups and the first 500 room views (train), both validation sets (hard links);
#   data/s2d_mix66: data/s2d66's areas with data/s2d24b/area_5a, as in stage 26
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage66.yaml --data-root data/t10k_mix66s --data-root2 data/s2d_mix66 \
#             --init models/demo/t4t_demo.pth --drop-path 0 --out runs/demo66
# (1 epoch = 300 iterations; two epochs, each image seen twice with different corruptions)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 66
TRAIN:
    EPOCHS: 2
    MODEL_SAVE_DIR: 'runs/demo66'
AUG:
    COLOR_JITTER: 0.2
    CORRUPT_PROB: 0.5
    CORRUPT_MAX_SEVERITY: 5
