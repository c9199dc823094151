# The demo model's stage 39: stage 38 continued, without the encoder's stochastic depth, one pass
# over new images in stage 24's mix: 5000 close-ups of seed 271, 1250 room views of seed 273 at
# 192x256, 2500 general views of seed 272 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c39    --train 5000 --val 100 --test 0 --size 256x256 --seed 271
#   t4t sim dataset --format trans10k --out data/t10k_room39 --train 1250 --val 50  --test 0 --size 192x256 --seed 273 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d39  --train 2500 --val 100 --test 0 --size 256x256 --seed 272
#   (mixes data/t10k_mix39 and data/s2d_mix39 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo38/best.pth --out runs/demo38/t4t_demo38.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage39.yaml --data-root data/t10k_mix39 --data-root2 data/s2d_mix39 \
#             --init runs/demo38/t4t_demo38.pth --drop-path 0 --out runs/demo39
# (1 epoch = 781 iterations)
# Stage 40, the shipped weights, is no training run: the element-wise mean of the last four endpoints,
# stages 35, 37, 38 and 39 (the window chosen on 600 validation close-ups of seed 1001, see
# docs/demo_model.md):
#   t4t convert --checkpoint runs/demo35/best.pth --average runs/demo37/best.pth runs/demo38/best.pth \
#               runs/demo39/best.pth --out models/demo/t4t_demo.pth --model pvtv2_b1 --classes 12,13 \
#               --dtype float16 --state-dict-only
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 39
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo39'
