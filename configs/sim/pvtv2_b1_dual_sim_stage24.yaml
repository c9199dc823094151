# The demo model's twenty-fourth stage: stage 21 (shipped until stage 27) with the encoder's stochastic depth
# off (--drop-path 0; every earlier stage trained with the default 0.1). Stage 21 underfits: on 200 of
# its own training close-ups (seed 121) it scores 86.4%, hardly more than the 84.5% of the unseen
# close-up splits, and every pass here is over images it never saw, so the regularisation only costs
# fit. One pass over 6250 new transparency images (5000 close-ups of seed 151, 1250 room views of
# seed 153 at 192x256) beside 2500 new general views (seed 152), stage 19's settings otherwise (OHEM
# cross-entropy, AdamW 5e-5).
#   t4t sim dataset --format trans10k --out data/t10k_c24    --train 5000 --val 100 --test 0 --size 256x256 --seed 151
#   t4t sim dataset --format trans10k --out data/t10k_room24 --train 1250 --val 50  --test 0 --size 192x256 --seed 153 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d24  --train 2500 --val 100 --test 0 --size 256x256 --seed 152
#   t4t sim dataset --format stanford2d3d --out data/s2d24b --train 0    --val 100 --test 0 --size 256x256 --seed 12
#   H=data/t10k_mix24
#   for s in train validation; do mkdir -p $H/$s; for d in t10k_c24 t10k_room24; do cp -rl data/$d/$s/. $H/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix24/$a; cp -rl data/s2d24/$a/. data/s2d_mix24/$a/; done
#   cp -rl data/s2d24b/area_5a data/s2d_mix24/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage24.yaml --data-root data/t10k_mix24 --data-root2 data/s2d_mix24 \
#             --init runs/t4t_demo21.pth --drop-path 0 --out runs/demo24
#   (stage 21's float16 weights, shipped until stage 27: git show 6f51407:models/demo/t4t_demo.pth > runs/t4t_demo21.pth)
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage19.yaml
SEED: 24
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo24'
