# The demo model's stage 59: the second chain from stage 51, stage 58 continued (its float16 weights), without the
# encoder's stochastic depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 451, 1250 room views of
# seed 453 at 192x256, 2500 general views of seed 452 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c59    --train 5000 --val 100 --test 0 --size 256x256 --seed 451
#   t4t sim dataset --format trans10k --out data/t10k_room59 --train 1250 --val 50  --test 0 --size 192x256 --seed 453 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d59  --train 2500 --val 100 --test 0 --size 256x256 --seed 452
#   (mixes data/t10k_mix59 and data/s2d_mix59 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo58/best.pth --out runs/demo58/t4t_demo58.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage59.yaml --data-root data/t10k_mix59 --data-root2 data/s2d_mix59 \
#             --init runs/demo58/t4t_demo58.pth --drop-path 0 --out runs/demo59
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 59
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo59'
# Stage 60, the shipped weights: the mean of stage 51 (the weights shipped before, itself the mean of eleven
# endpoints) and stages 57, 58 and 59, each counted once (the window chosen on the validation close-ups of seed 1001):
#   t4t convert --checkpoint models/demo/t4t_demo.pth --average runs/demo57/t4t_demo57.pth runs/demo58/t4t_demo58.pth \
#               runs/demo59/t4t_demo59.pth --out models/demo/t4t_demo.pth --model pvtv2_b1 --classes 12,13 \
#               --dtype float16 --state-dict-only
