# The demo model's stage 57: the second chain from stage 51, stage 56 continued (its float16 weights), without the
# encoder's stochastic depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 431, 1250 room views of
# seed 433 at 192x256, 2500 general views of seed 432 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c57    --train 5000 --val 100 --test 0 --size 256x256 --seed 431
#   t4t sim dataset --format trans10k --out data/t10k_room57 --train 1250 --val 50  --test 0 --size 192x256 --seed 433 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d57  --train 2500 --val 100 --test 0 --size 256x256 --seed 432
#   (mixes data/t10k_mix57 and data/s2d_mix57 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo56/best.pth --out runs/demo56/t4t_demo56.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage57.yaml --data-root data/t10k_mix57 --data-root2 data/s2d_mix57 \
#             --init runs/demo56/t4t_demo56.pth --drop-path 0 --out runs/demo57
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 57
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo57'
