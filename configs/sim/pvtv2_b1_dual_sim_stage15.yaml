# The demo model's fifteenth stage: the shipped stage 13 (pvtv2_b1_dual_sim_stage13.yaml) moves to a
# 192x192 input. At 128x128 it underfit the small glass things (eyeglasses, cups, bottles, shelves lose
# their thin parts to background) and more data or epochs no longer helped (a fourteenth one-pass stage
# on 45800 new images gained nothing); at 192x192 those parts get 2.25 times the pixels. Two passes over
# 9000 new transparency images (the first 8000 close-ups of seed 91 and the first 1000 whole-room views of
# seed 93) and 4000 new general views (seed 92), all rendered at 192x192 (room views 144x192).
#   t4t sim dataset --format trans10k     --out data/t10k_c15    --train 14000 --val 100 --test 200 --size 192x192 --seed 91
#   t4t sim dataset --format trans10k     --out data/t10k_room15 --train 2000  --val 100 --test 200 --size 144x192 --seed 93 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d15       --train 4000  --val 100 --test 200 --size 192x192 --seed 92
#   t4t sim dataset --format stanford2d3d --out data/s2d15b      --train 0     --val 100 --test 200 --size 192x192 --seed 12  # only its areas 5a/5b (validation) are used
#   H=data/t10k_mix15; mkdir -p $H/train/images $H/train/masks_12 $H/validation
#   for d in t10k_c15 t10k_room15; do cp -rl data/$d/validation/. $H/validation/; done
#   for i in $(seq -f %07g 0 7999); do ln data/t10k_c15/train/images/sim_91_$i.jpg $H/train/images/; ln data/t10k_c15/train/masks_12/sim_91_${i}_mask.png $H/train/masks_12/; done
#   for i in $(seq -f %07g 0 999);  do ln data/t10k_room15/train/images/sim_93_$i.jpg $H/train/images/; ln data/t10k_room15/train/masks_12/sim_93_${i}_mask.png $H/train/masks_12/; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix15/$a; cp -rl data/s2d15/$a/. data/s2d_mix15/$a/; done
#   cp -rl data/s2d15b/area_5a data/s2d15b/area_5b data/s2d_mix15/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage15.yaml --data-root data/t10k_mix15 --data-root2 data/s2d_mix15 \
#             --init models/demo/t4t_demo.pth --out runs/demo15
# (--init: the stage-13 weights, float16, loaded as float32; 1 epoch = 1125 iterations, 2 epochs)
# Everything else as in stage 13's file (and, through its _BASE_s, stages 12, 11 and 10 and the first stage's).
_BASE_: pvtv2_b1_dual_sim_stage13.yaml
SEED: 15
TRAIN:
    EPOCHS: 2
    CROP_SIZE: (192, 192)
    BASE_SIZE: 192
    MODEL_SAVE_DIR: 'runs/demo15'
TEST:
    CROP_SIZE: (192, 192)
SOLVER:
    LR: 0.0001
