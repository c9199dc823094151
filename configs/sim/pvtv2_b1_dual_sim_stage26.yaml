# The demo model's twenty-sixth stage: stage 25 continued, still without the encoder's stochastic
# depth, on one pass over new images in stage 24's mix: 5000 close-ups of seed 161, 1250 room views of
# seed 163 at 192x256, 2500 general views of seed 162 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c26    --train 5000 --val 100 --test 0 --size 256x256 --seed 161
#   t4t sim dataset --format trans10k --out data/t10k_room26 --train 1250 --val 50  --test 0 --size 192x256 --seed 163 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d26  --train 2500 --val 100 --test 0 --size 256x256 --seed 162
#   t4t sim dataset --format stanford2d3d --out data/s2d24b --train 0    --val 100 --test 0 --size 256x256 --seed 12
#   H=data/t10k_mix26
#   for s in train validation; do mkdir -p $H/$s; for d in t10k_c26 t10k_room26; do cp -rl data/$d/$s/. $H/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix26/$a; cp -rl data/s2d26/$a/. data/s2d_mix26/$a/; done
#   cp -rl data/s2d24b/area_5a data/s2d_mix26/
#   t4t convert --checkpoint runs/demo25/best.pth --out runs/demo25/t4t_demo25.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage26.yaml --data-root data/t10k_mix26 --data-root2 data/s2d_mix26 \
#             --init runs/demo25/t4t_demo25.pth --drop-path 0 --out runs/demo26
# (1 epoch = 781 iterations)
# Stage 27, the shipped weights until stage 32 (see stage 31's file), is no training run: the element-wise mean of stages 24, 25 and 26
#   t4t convert --checkpoint runs/demo24/best.pth --average runs/demo25/best.pth runs/demo26/best.pth \
#               --out models/demo/t4t_demo.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
_BASE_: pvtv2_b1_dual_sim_stage25.yaml
SEED: 26
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo26'
