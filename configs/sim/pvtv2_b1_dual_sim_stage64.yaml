# The demo model's stage 64: the third chain from stage 60 goes on, stage 63 continued (its float16 weights), without the encoder's
# stochastic depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 491, 1250 room views of
# seed 493 at 192x256, 2500 general views of seed 492 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c64    --train 5000 --val 100 --test 0 --size 256x256 --seed 491
#   t4t sim dataset --format trans10k --out data/t10k_room64 --train 1250 --val 50  --test 0 --size 192x256 --seed 493 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d64  --train 2500 --val 100 --test 0 --size 256x256 --seed 492
#   (mixes data/t10k_mix64 and data/s2d_mix64 as in stage 26, with data/s2d24b/area_5a)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage64.yaml --data-root data/t10k_mix64 --data-root2 data/s2d_mix64 \
#             --init runs/demo63/t4t_demo63.pth --drop-path 0 --out runs/demo64
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 64
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo64'
# Stage 65, the shipped weights: the mean of stage 60 (the weights shipped before) counted twice and stages 61, 62, 63
# and 64 once each (the window and weights chosen on the validation close-ups of seed 1001):
#   t4t convert --checkpoint models/demo/t4t_demo.pth --average runs/demo61/t4t_demo61.pth runs/demo62/t4t_demo62.pth \
#               runs/demo63/t4t_demo63.pth runs/demo64/t4t_demo64.pth --weights 2,1,1,1,1 --out models/demo/t4t_demo.pth \
#               --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
