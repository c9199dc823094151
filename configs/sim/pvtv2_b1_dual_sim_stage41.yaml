# The demo model's stage 41: stage 39 continued, without the encoder's stochastic depth, one pass
# over new images in stage 24's mix: 5000 close-ups of seed 291, 1250 room views of seed 293 at
# 192x256, 2500 general views of seed 292 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c41    --train 5000 --val 100 --test 0 --size 256x256 --seed 291
#   t4t sim dataset --format trans10k --out data/t10k_room41 --train 1250 --val 50  --test 0 --size 192x256 --seed 293 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d41  --train 2500 --val 100 --test 0 --size 256x256 --seed 292
#   (mixes data/t10k_mix41 and data/s2d_mix41 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo39/best.pth --out runs/demo39/t4t_demo39.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage41.yaml --data-root data/t10k_mix41 --data-root2 data/s2d_mix41 \
#             --init runs/demo39/t4t_demo39.pth --drop-path 0 --out runs/demo41
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 41
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo41'
