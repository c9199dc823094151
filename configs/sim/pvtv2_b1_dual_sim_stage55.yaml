# The demo model's stage 55, a try: stage 54 continued at its larger
# input, 320x320 (more pixels for the thin parts of small glass things), AdamW 5e-5, without the
# encoder's stochastic depth, one pass over new images in stage 24's mix rendered at that size: 5000
# close-ups of seed 411, 1250 room views of seed 413 at 240x320, 2500 general views of seed 412 (the
# general validation views of seed 12, rendered at 320x320).
#   t4t sim dataset --format trans10k --out data/t10k_c55    --train 5000 --val 100 --test 0 --size 320x320 --seed 411
#   t4t sim dataset --format trans10k --out data/t10k_room55 --train 1250 --val 50  --test 0 --size 240x320 --seed 413 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d55  --train 2500 --val 100 --test 0 --size 320x320 --seed 412
#   (mixes data/t10k_mix55 and data/s2d_mix55 as in stage 26, with stage 54's data/s2d54b/area_5a)
#   t4t convert --checkpoint runs/demo54/best.pth --out runs/demo54/t4t_demo54.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage55.yaml --data-root data/t10k_mix55 --data-root2 data/s2d_mix55 \
#             --init runs/demo54/t4t_demo54.pth --drop-path 0 --out runs/demo55
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 55
TRAIN:
    CROP_SIZE: (320, 320)
    BASE_SIZE: 320
    MODEL_SAVE_DIR: 'runs/demo55'
TEST:
    CROP_SIZE: (320, 320)
