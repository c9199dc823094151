# The demo model's twenty-first stage: stage 19 (pvtv2_b1_dual_sim_stage19.yaml, 256x256) for one pass
# over 10000 transparency images it never saw, a fifth of them whole-room views (8000 close-ups of seed
# 121, 2000 room views of seed 123 at 192x256; stage 19 had one in nine), beside stage 18's 3000 general
# views, with stage 19's settings (OHEM cross-entropy, AdamW 5e-5). The twentieth try, the Lovász loss on
# 3000 of these images, lost 0.4-1.1 points on the close-ups and is not part of the recipe.
#   t4t sim dataset --format trans10k --out data/t10k_c20    --train 8000 --val 100 --test 0 --size 256x256 --seed 121
#   t4t sim dataset --format trans10k --out data/t10k_room20 --train 2000 --val 50  --test 0 --size 192x256 --seed 123 --room-views 1
#   H=data/t10k_mix20
#   for s in train validation; do mkdir -p $H/$s; for d in t10k_c20 t10k_room20; do cp -rl data/$d/$s/. $H/$s/; done; done
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage21.yaml --data-root data/t10k_mix20 --data-root2 data/s2d_mix18 \
#             --init runs/demo19/t4t_demo19.pth --out runs/demo21
# (--init: stage 19's best.pth converted to float16 as the first stage's file says; 1 epoch = 1250 iterations)
_BASE_: pvtv2_b1_dual_sim_stage19.yaml
SEED: 21
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo21'
