# The demo model's twenty-ninth stage: stage 27 (the mean of stages 24-26, shipped before stage 32) continued, still without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 181, 1250 room views of
# seed 183 at 192x256, 2500 general views of seed 182 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c29    --train 5000 --val 100 --test 0 --size 256x256 --seed 181
#   t4t sim dataset --format trans10k --out data/t10k_room29 --train 1250 --val 50  --test 0 --size 192x256 --seed 183 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d29  --train 2500 --val 100 --test 0 --size 256x256 --seed 182
#   (mixes data/t10k_mix29 and data/s2d_mix29 as in stage 26, with data/s2d24b/area_5a)
#   (runs/t4t_demo27.pth: stage 27's weights, the command at the end of stage 26's file with that --out)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage29.yaml --data-root data/t10k_mix29 --data-root2 data/s2d_mix29 \
#             --init runs/t4t_demo27.pth --drop-path 0 --out runs/demo29
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 29
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo29'
