# The demo model's stage 45: stage 43 continued, without the encoder's stochastic depth, one pass
# over new images in stage 24's mix: 5000 close-ups of seed 321, 1250 room views of seed 323 at
# 192x256, 2500 general views of seed 322 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c45    --train 5000 --val 100 --test 0 --size 256x256 --seed 321
#   t4t sim dataset --format trans10k --out data/t10k_room45 --train 1250 --val 50  --test 0 --size 192x256 --seed 323 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d45  --train 2500 --val 100 --test 0 --size 256x256 --seed 322
#   (mixes data/t10k_mix45 and data/s2d_mix45 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo43/best.pth --out runs/demo43/t4t_demo43.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage45.yaml --data-root data/t10k_mix45 --data-root2 data/s2d_mix45 \
#             --init runs/demo43/t4t_demo43.pth --drop-path 0 --out runs/demo45
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 45
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo45'
