# The demo model's thirty-first stage: stage 30 continued, still without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 211, 1250 room views of
# seed 213 at 192x256, 2500 general views of seed 212 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c31    --train 5000 --val 100 --test 0 --size 256x256 --seed 211
#   t4t sim dataset --format trans10k --out data/t10k_room31 --train 1250 --val 50  --test 0 --size 192x256 --seed 213 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d31  --train 2500 --val 100 --test 0 --size 256x256 --seed 212
#   (mixes data/t10k_mix31 and data/s2d_mix31 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo30/best.pth --out runs/demo30/t4t_demo30.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage31.yaml --data-root data/t10k_mix31 --data-root2 data/s2d_mix31 \
#             --init runs/demo30/t4t_demo30.pth --drop-path 0 --out runs/demo31
# (1 epoch = 781 iterations)
# Stage 32, the shipped weights until stage 36, is no training run: the element-wise mean of stages 24, 25, 26, 29, 30
# and 31, made from stage 27 (the mean of the first three; runs/t4t_demo27.pth as in stage 29's file) given three times:
#   t4t convert --checkpoint runs/t4t_demo27.pth --average runs/t4t_demo27.pth runs/t4t_demo27.pth \
#               runs/demo29/best.pth runs/demo30/best.pth runs/demo31/best.pth \
#               --out models/demo/t4t_demo.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 31
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo31'
