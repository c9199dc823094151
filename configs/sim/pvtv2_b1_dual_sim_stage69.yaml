# The demo model's stage 69 (issue 42; half of the shipped stage 70): stage 65 continued with stage 67's corruption
# augmentation (half the images get one corruption of the suite, severity 1..5, noise, fog and contrast twice as
# often), and with **walk views** in both heads' mixes, so the corridor seen from walking height that the walks need
# is rehearsed (stages 66-68 lost it: docs/robustness.md): 2000 close-ups of seed 591, 1000 close-ups of the wide
# appearance of seed 596, 1200 views at 192x256 of seed 593 (half walk views, a third of the rest room views),
# 1500 general views of seed 592 and 700 general walk views of seed 594. Walk views are walks of their own
# (scene indices disjoint from sim-bench's, t4t/sim/dataset.h).
#   t4t sim dataset --format trans10k     --out data/t10k_c69    --train 2000 --val 50 --test 0 --size 256x256 --seed 591
#   t4t sim dataset --format trans10k     --out data/t10k_w69    --train 1000 --val 0  --test 0 --size 256x256 --seed 596 --appearance wide
#   t4t sim dataset --format trans10k     --out data/t10k_rw69   --train 1200 --val 0  --test 0 --size 192x256 --seed 593 --room-views 0.35 --walk-views 0.5
#   t4t sim dataset --format stanford2d3d --out data/s2d69       --train 1500 --val 50 --test 0 --size 256x256 --seed 592
#   t4t sim dataset --format stanford2d3d --out data/s2d_walk69  --train 700  --val 0  --test 0 --size 192x256 --seed 594 --walk-views 1
#   data/t10k_mix69: the three trans10k train splits, t10k_c69's validation (hard links)
#   data/s2d_mix69: the areas of s2d69 and s2d_walk69 (hard links)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage69.yaml --data-root data/t10k_mix69 --data-root2 data/s2d_mix69 \
#             --init runs/t4t_demo65.pth --drop-path 0 --out runs/demo69
# (--init: stage 65, which was models/demo/t4t_demo.pth until stage 70 shipped; `git show 89047f2:models/demo/t4t_demo.pth`)
# Then stage 70, the shipped weights: t4t convert --checkpoint runs/t4t_demo65.pth --average runs/demo69/best.pth
#   --out models/demo/t4t_demo.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
_BASE_: pvtv2_b1_dual_sim_stage67.yaml
SEED: 69
TRAIN:
    EPOCHS: 4
    MODEL_SAVE_DIR: 'runs/demo69'
SOLVER:
    LR: 5e-05
