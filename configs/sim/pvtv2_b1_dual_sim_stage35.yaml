# The demo model's thirty-fifth stage: stage 34 continued, still without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 241, 1250 room views of
# seed 243 at 192x256, 2500 general views of seed 242 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c35    --train 5000 --val 100 --test 0 --size 256x256 --seed 241
#   t4t sim dataset --format trans10k --out data/t10k_room35 --train 1250 --val 50  --test 0 --size 192x256 --seed 243 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d35  --train 2500 --val 100 --test 0 --size 256x256 --seed 242
#   (mixes data/t10k_mix35 and data/s2d_mix35 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo34/best.pth --out runs/demo34/t4t_demo34.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage35.yaml --data-root data/t10k_mix35 --data-root2 data/s2d_mix35 \
#             --init runs/demo34/t4t_demo34.pth --drop-path 0 --out runs/demo35
# (1 epoch = 781 iterations)
# Stage 36, the shipped weights, is no training run: the element-wise mean of stages 24-26, 29-31
# and 33-35, made from stage 32 (the mean of the first six: the command at the end of stage 31's file,
# with --out runs/t4t_demo32.pth) given six times:
#   t4t convert --checkpoint runs/t4t_demo32.pth --average runs/t4t_demo32.pth runs/t4t_demo32.pth \
#               runs/t4t_demo32.pth runs/t4t_demo32.pth runs/t4t_demo32.pth \
#               runs/demo33/best.pth runs/demo34/best.pth runs/demo35/best.pth \
#               --out models/demo/t4t_demo.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 35
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo35'
