# The demo model's twenty-eighth stage (a try, not shipped): stage 26 continued, still without the encoder's stochastic
# depth, one pass over new images in stage 24's mix: 5000 close-ups of seed 171, 1250 room views of
# seed 173 at 192x256, 2500 general views of seed 172 (the general validation views of seed 12 as before).
#   t4t sim dataset --format trans10k --out data/t10k_c28    --train 5000 --val 100 --test 0 --size 256x256 --seed 171
#   t4t sim dataset --format trans10k --out data/t10k_room28 --train 1250 --val 50  --test 0 --size 192x256 --seed 173 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d28  --train 2500 --val 100 --test 0 --size 256x256 --seed 172
#   (mixes data/t10k_mix28 and data/s2d_mix28 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo26/best.pth --out runs/demo26/t4t_demo26.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage28.yaml --data-root data/t10k_mix28 --data-root2 data/s2d_mix28 \
#             --init runs/demo26/t4t_demo26.pth --drop-path 0 --out runs/demo28
# (1 epoch = 781 iterations)
# Its use is as a fourth endpoint of the average (stage 27 + this one):
#   t4t convert --checkpoint runs/demo24/best.pth --average runs/demo25/best.pth runs/demo26/best.pth runs/demo28/best.pth \
#               --out runs/t4t_demo_avg4.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 28
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo28'
