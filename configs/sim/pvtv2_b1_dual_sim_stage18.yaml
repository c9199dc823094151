# The demo model's eighteenth stage: stage 16 (pvtv2_b1_dual_sim_stage16.yaml, 192x192) moves to a 256x256
# input. At 192x192 repeated passes flattened out (a seventeenth stage, one more pass over stage 15's images
# at 3e-5, moved the close-up splits by -0.5..+0.5 and was not shipped), and eyeglasses, cups and shelves
# still lost their thin parts; 256x256 gives them 1.78 times the pixels. Two passes over 8000 new
# transparency images (7000 close-ups of seed 101, 1000 whole-room views of seed 103 at 192x256) and
# 3000 new general views (seed 102), all rendered at 256x256.
#   t4t sim dataset --format trans10k     --out data/t10k_c18    --train 7000 --val 100 --test 0 --size 256x256 --seed 101
#   t4t sim dataset --format trans10k     --out data/t10k_room18 --train 1000 --val 50  --test 0 --size 192x256 --seed 103 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d18       --train 3000 --val 100 --test 0 --size 256x256 --seed 102
#   t4t sim dataset --format stanford2d3d --out data/s2d18b      --train 0    --val 100 --test 0 --size 256x256 --seed 12  # only its area 5a (validation)
#   H=data/t10k_mix18
#   for s in train validation; do mkdir -p $H/$s; for d in t10k_c18 t10k_room18; do cp -rl data/$d/$s/. $H/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix18/$a; cp -rl data/s2d18/$a/. data/s2d_mix18/$a/; done
#   cp -rl data/s2d18b/area_5a data/s2d_mix18/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage18.yaml --data-root data/t10k_mix18 --data-root2 data/s2d_mix18 \
#             --init models/demo/t4t_demo.pth --out runs/demo18
# (--init: the shipped stage-16 weights, float16, loaded as float32; 1 epoch = 1000 iterations, 2 epochs)
# Everything else as in stage 16's file (and, through its _BASE_s, the earlier stages' files).
_BASE_: pvtv2_b1_dual_sim_stage16.yaml
SEED: 18
TRAIN:
    EPOCHS: 2
    CROP_SIZE: (256, 256)
    BASE_SIZE: 256
    MODEL_SAVE_DIR: 'runs/demo18'
TEST:
    CROP_SIZE: (256, 256)
SOLVER:
    LR: 0.0001
