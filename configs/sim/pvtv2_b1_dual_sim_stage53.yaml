# The demo model's stage 53: stage 51 (the shipped weights until now) continued at a fifth of the rate
# (AdamW 1e-5 instead of 5e-5), without the encoder's stochastic depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 391, 1250 room views of seed 393
# at 192x256, 2500 general views of seed 392 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c53    --train 5000 --val 100 --test 0 --size 256x256 --seed 391
#   t4t sim dataset --format trans10k --out data/t10k_room53 --train 1250 --val 50  --test 0 --size 192x256 --seed 393 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d53  --train 2500 --val 100 --test 0 --size 256x256 --seed 392
#   (mixes data/t10k_mix53 and data/s2d_mix53 as in stage 26, with data/s2d24b/area_5a)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage53.yaml --data-root data/t10k_mix53 --data-root2 data/s2d_mix53 \
#             --init models/demo/t4t_demo.pth --drop-path 0 --out runs/demo53
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 53
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo53'
SOLVER:
    LR: 0.00001
