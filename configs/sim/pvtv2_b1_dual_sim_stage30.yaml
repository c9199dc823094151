# The demo model's thirtieth stage: stage 29 continued, still without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 191, 1250 room views of
# seed 193 at 192x256, 2500 general views of seed 192 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c30    --train 5000 --val 100 --test 0 --size 256x256 --seed 191
#   t4t sim dataset --format trans10k --out data/t10k_room30 --train 1250 --val 50  --test 0 --size 192x256 --seed 193 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d30  --train 2500 --val 100 --test 0 --size 256x256 --seed 192
#   (mixes data/t10k_mix30 and data/s2d_mix30 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo29/best.pth --out runs/demo29/t4t_demo29.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage30.yaml --data-root data/t10k_mix30 --data-root2 data/s2d_mix30 \
#             --init runs/demo29/t4t_demo29.pth --drop-path 0 --out runs/demo30
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 30
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo30'
