# The demo model's nineteenth stage: stage 18 (pvtv2_b1_dual_sim_stage18.yaml, 256x256) for one pass over
# 9000 transparency images it never saw (8000 close-ups of seed 111, 1000 whole-room views of seed 113 at
# 192x256) beside stage 18's 3000 general views, at half its learning rate: at 192x192 it was new images,
# not more passes, that still gained (stage 16 against the seventeenth try).
#   t4t sim dataset --format trans10k --out data/t10k_c19    --train 8000 --val 100 --test 0 --size 256x256 --seed 111
#   t4t sim dataset --format trans10k --out data/t10k_room19 --train 1000 --val 50  --test 0 --size 192x256 --seed 113 --room-views 1
#   H=data/t10k_mix19
#   for s in train validation; do mkdir -p $H/$s; for d in t10k_c19 t10k_room19; do cp -rl data/$d/$s/. $H/$s/; done; done
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage19.yaml --data-root data/t10k_mix19 --data-root2 data/s2d_mix18 \
#             --init runs/demo18/t4t_demo18.pth --out runs/demo19
# (--init: stage 18's best.pth converted to float16 as the first stage's file says; 1 epoch = 1125 iterations)
_BASE_: pvtv2_b1_dual_sim_stage18.yaml
SEED: 19
TRAIN:
    EPOCHS: 1
    MODEL_SAVE_DIR: 'runs/demo19'
SOLVER:
    LR: 0.00005
