# The demo model's stage 49: stage 48 continued, without the encoder's stochastic depth, one pass
# over new images in stage 24's mix: 5000 close-ups of seed 361, 1250 room views of seed 363 at
# 192x256, 2500 general views of seed 362 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c49    --train 5000 --val 100 --test 0 --size 256x256 --seed 361
#   t4t sim dataset --format trans10k --out data/t10k_room49 --train 1250 --val 50  --test 0 --size 192x256 --seed 363 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d49  --train 2500 --val 100 --test 0 --size 256x256 --seed 362
#   (mixes data/t10k_mix49 and data/s2d_mix49 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo48/best.pth --out runs/demo48/t4t_demo48.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage49.yaml --data-root data/t10k_mix49 --data-root2 data/s2d_mix49 \
#             --init runs/demo48/t4t_demo48.pth --drop-path 0 --out runs/demo49
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 49
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo49'
