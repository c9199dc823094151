# The demo model's stage 54, a try: stage 51 (the shipped weights until now) continued at a larger
# input, 320x320 (more pixels for the thin parts of small glass things), AdamW 5e-5, without the
# encoder's stochastic depth, one pass over new images in stage 24's mix rendered at that size: 5000
# close-ups of seed 401, 1250 room views of seed 403 at 240x320, 2500 general views of seed 402 (the
# general validation views of seed 12, rendered at 320x320).
#   t4t sim dataset --format trans10k --out data/t10k_c54    --train 5000 --val 100 --test 0 --size 320x320 --seed 401
#   t4t sim dataset --format trans10k --out data/t10k_room54 --train 1250 --val 50  --test 0 --size 240x320 --seed 403 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d54  --train 2500 --val 100 --test 0 --size 320x320 --seed 402
#   t4t sim dataset --format stanford2d3d --out data/s2d54b --train 0    --val 100 --test 0 --size 320x320 --seed 12
#   (mixes data/t10k_mix54 and data/s2d_mix54 as in stage 26, with data/s2d54b/area_5a)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage54.yaml --data-root data/t10k_mix54 --data-root2 data/s2d_mix54 \
#             --init models/demo/t4t_demo.pth --drop-path 0 --out runs/demo54
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 54
TRAIN:
    CROP_SIZE: (320, 320)
    BASE_SIZE: 320
    MODEL_SAVE_DIR: 'runs/demo54'
TEST:
    CROP_SIZE: (320, 320)
