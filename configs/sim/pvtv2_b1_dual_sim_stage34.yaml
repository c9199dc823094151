# The demo model's thirty-fourth stage: stage 33 continued, still without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 231, 1250 room views of
# seed 233 at 192x256, 2500 general views of seed 232 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c34    --train 5000 --val 100 --test 0 --size 256x256 --seed 231
#   t4t sim dataset --format trans10k --out data/t10k_room34 --train 1250 --val 50  --test 0 --size 192x256 --seed 233 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d34  --train 2500 --val 100 --test 0 --size 256x256 --seed 232
#   (mixes data/t10k_mix34 and data/s2d_mix34 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo33/best.pth --out runs/demo33/t4t_demo33.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage34.yaml --data-root data/t10k_mix34 --data-root2 data/s2d_mix34 \
#             --init runs/demo33/t4t_demo33.pth --drop-path 0 --out runs/demo34
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 34
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo34'
