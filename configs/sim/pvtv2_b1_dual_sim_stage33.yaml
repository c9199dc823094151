# The demo model's thirty-third stage: stage 31 continued, still without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 221, 1250 room views of
# seed 223 at 192x256, 2500 general views of seed 222 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c33    --train 5000 --val 100 --test 0 --size 256x256 --seed 221
#   t4t sim dataset --format trans10k --out data/t10k_room33 --train 1250 --val 50  --test 0 --size 192x256 --seed 223 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d33  --train 2500 --val 100 --test 0 --size 256x256 --seed 222
#   (mixes data/t10k_mix33 and data/s2d_mix33 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo31/best.pth --out runs/demo31/t4t_demo31.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage33.yaml --data-root data/t10k_mix33 --data-root2 data/s2d_mix33 \
#             --init runs/demo31/t4t_demo31.pth --drop-path 0 --out runs/demo33
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 33
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo33'
