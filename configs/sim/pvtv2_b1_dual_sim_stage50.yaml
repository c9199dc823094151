# The demo model's stage 50: stage 49 continued, without the encoder's stochastic depth, one pass
# over new images in stage 24's mix: 5000 close-ups of seed 371, 1250 room views of seed 373 at
# 192x256, 2500 general views of seed 372 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c50    --train 5000 --val 100 --test 0 --size 256x256 --seed 371
#   t4t sim dataset --format trans10k --out data/t10k_room50 --train 1250 --val 50  --test 0 --size 192x256 --seed 373 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d50  --train 2500 --val 100 --test 0 --size 256x256 --seed 372
#   (mixes data/t10k_mix50 and data/s2d_mix50 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo49/best.pth --out runs/demo49/t4t_demo49.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage50.yaml --data-root data/t10k_mix50 --data-root2 data/s2d_mix50 \
#             --init runs/demo49/t4t_demo49.pth --drop-path 0 --out runs/demo50
# (1 epoch = 781 iterations)
# Stage 51, the shipped weights, is no training run: the element-wise mean of the last eleven
# endpoints, stages 38, 39, 41-43 and 45-50 (the window chosen on 600 validation close-ups of seed
# 1001, see docs/demo_model.md):
#   t4t convert --checkpoint runs/demo38/best.pth --average runs/demo39/best.pth runs/demo41/best.pth \
#               runs/demo42/best.pth runs/demo43/best.pth runs/demo45/best.pth runs/demo46/best.pth \
#               runs/demo47/best.pth runs/demo48/best.pth runs/demo49/best.pth runs/demo50/best.pth \
#               --out models/demo/t4t_demo.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 50
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo50'
