# The demo model's twenty-third stage, on the generator whose doors in glass walls stand door-high
# under a transom (before, a door panel ran the wall's full height and differed from the panels
# beside it only by its handles, and the close-ups confused glass door and glass wall most of all).
# The shipped stage 21 (models/demo/t4t_demo.pth) for one pass over 7500 transparency images it never
# saw, a fifth of them whole-room views (6000 close-ups of seed 141, 1500 room views of seed 143 at
# 192x256), beside 3000 new general views of seed 142, with stage 19's settings (OHEM cross-entropy,
# AdamW 5e-5).
#   t4t sim dataset --format trans10k --out data/t10k_c23    --train 6000 --val 100 --test 0 --size 256x256 --seed 141
#   t4t sim dataset --format trans10k --out data/t10k_room23 --train 1500 --val 50  --test 0 --size 192x256 --seed 143 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d23  --train 3000 --val 100 --test 0 --size 256x256 --seed 142
#   t4t sim dataset --format stanford2d3d --out data/s2d23b --train 0    --val 100 --test 0 --size 256x256 --seed 12
#   H=data/t10k_mix23
#   for s in train validation; do mkdir -p $H/$s; for d in t10k_c23 t10k_room23; do cp -rl data/$d/$s/. $H/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix23/$a; cp -rl data/s2d23/$a/. data/s2d_mix23/$a/; done
#   cp -rl data/s2d23b/area_5a data/s2d_mix23/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage23.yaml --data-root data/t10k_mix23 --data-root2 data/s2d_mix23 \
#             --init models/demo/t4t_demo.pth --out runs/demo23
# (1 epoch = 937 iterations)
_BASE_: pvtv2_b1_dual_sim_stage19.yaml
SEED: 23
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo23'
