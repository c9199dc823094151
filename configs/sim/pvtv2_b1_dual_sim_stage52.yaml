# The demo model's stage 52: stage 51 (the shipped weights until now, the mean of eleven endpoints) continued, without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 381, 1250 room views of seed 383
# at 192x256, 2500 general views of seed 382 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c52    --train 5000 --val 100 --test 0 --size 256x256 --seed 381
#   t4t sim dataset --format trans10k --out data/t10k_room52 --train 1250 --val 50  --test 0 --size 192x256 --seed 383 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d52  --train 2500 --val 100 --test 0 --size 256x256 --seed 382
#   (mixes data/t10k_mix52 and data/s2d_mix52 as in stage 26, with data/s2d24b/area_5a)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage52.yaml --data-root data/t10k_mix52 --data-root2 data/s2d_mix52 \
#             --init models/demo/t4t_demo.pth --drop-path 0 --out runs/demo52
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 52
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo52'
