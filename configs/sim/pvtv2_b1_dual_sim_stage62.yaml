# The demo model's stage 62: the third chain from stage 60 goes on, stage 61 continued (its float16 weights), without the encoder's
# stochastic depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 471, 1250 room views of
# seed 473 at 192x256, 2500 general views of seed 472 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c62    --train 5000 --val 100 --test 0 --size 256x256 --seed 471
#   t4t sim dataset --format trans10k --out data/t10k_room62 --train 1250 --val 50  --test 0 --size 192x256 --seed 473 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d62  --train 2500 --val 100 --test 0 --size 256x256 --seed 472
#   (mixes data/t10k_mix62 and data/s2d_mix62 as in stage 26, with data/s2d24b/area_5a)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage62.yaml --data-root data/t10k_mix62 --data-root2 data/s2d_mix62 \
#             --init runs/demo61/t4t_demo61.pth --drop-path 0 --out runs/demo62
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 62
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo62'
