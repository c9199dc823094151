# The demo model's stage 46: stage 45 continued, without the encoder's stochastic depth, one pass
# over new images in stage 24's mix: 5000 close-ups of seed 331, 1250 room views of seed 333 at
# 192x256, 2500 general views of seed 332 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c46    --train 5000 --val 100 --test 0 --size 256x256 --seed 331
#   t4t sim dataset --format trans10k --out data/t10k_room46 --train 1250 --val 50  --test 0 --size 192x256 --seed 333 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d46  --train 2500 --val 100 --test 0 --size 256x256 --seed 332
#   (mixes data/t10k_mix46 and data/s2d_mix46 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo45/best.pth --out runs/demo45/t4t_demo45.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage46.yaml --data-root data/t10k_mix46 --data-root2 data/s2d_mix46 \
#             --init runs/demo45/t4t_demo45.pth --drop-path 0 --out runs/demo46
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 46
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo46'
