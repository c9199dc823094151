# The demo model's stage 56: the second chain from stage 51, stage 52 continued (its float16 weights), without the
# encoder's stochastic depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 421, 1250 room views of
# seed 423 at 192x256, 2500 general views of seed 422 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c56    --train 5000 --val 100 --test 0 --size 256x256 --seed 421
#   t4t sim dataset --format trans10k --out data/t10k_room56 --train 1250 --val 50  --test 0 --size 192x256 --seed 423 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d56  --train 2500 --val 100 --test 0 --size 256x256 --seed 422
#   (mixes data/t10k_mix56 and data/s2d_mix56 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo52/best.pth --out runs/demo52/t4t_demo52.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage56.yaml --data-root data/t10k_mix56 --data-root2 data/s2d_mix56 \
#             --init runs/demo52/t4t_demo52.pth --drop-path 0 --out runs/demo56
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 56
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo56'
