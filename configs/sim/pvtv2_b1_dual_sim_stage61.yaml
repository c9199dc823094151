# The demo model's stage 61: a third chain, from the shipped stage 60 (its float16 weights), without the encoder's
# stochastic depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 461, 1250 room views of
# seed 463 at 192x256, 2500 general views of seed 462 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c61    --train 5000 --val 100 --test 0 --size 256x256 --seed 461
#   t4t sim dataset --format trans10k --out data/t10k_room61 --train 1250 --val 50  --test 0 --size 192x256 --seed 463 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d61  --train 2500 --val 100 --test 0 --size 256x256 --seed 462
#   (mixes data/t10k_mix61 and data/s2d_mix61 as in stage 26, with data/s2d24b/area_5a)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage61.yaml --data-root data/t10k_mix61 --data-root2 data/s2d_mix61 \
#             --init models/demo/t4t_demo.pth --drop-path 0 --out runs/demo61
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 61
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo61'
