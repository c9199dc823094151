# The demo model's stage 48: stage 47 continued, without the encoder's stochastic depth, one pass
# over new images in stage 24's mix, but its 5000 close-ups of seed 351 were chosen from 10000:
# every scene showing a shelf, eyeglasses or a cup (3945 of them) and the first 1055 of the others
# (--prefer; the thin and small things are the weakest classes). 1250 room views of seed 353 at
# 192x256, 2500 general views of seed 352 (the general validation views of seed 12 as before).
# It gained nothing over a plain stage on the validation close-ups (85.42% against 85.43% for
# stage 47); the chain went on with plain stages.
#   t4t sim dataset --format trans10k --out data/t10k_c48    --train 5000 --val 100 --test 0 --size 256x256 --seed 351 \
#             --prefer eyeglass,cup,shelf --candidates 10000
#   t4t sim dataset --format trans10k --out data/t10k_room48 --train 1250 --val 50  --test 0 --size 192x256 --seed 353 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d48  --train 2500 --val 100 --test 0 --size 256x256 --seed 352
#   (mixes data/t10k_mix48 and data/s2d_mix48 as in stage 26, with data/s2d24b/area_5a)
#   t4t convert --checkpoint runs/demo47/best.pth --out runs/demo47/t4t_demo47.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage48.yaml --data-root data/t10k_mix48 --data-root2 data/s2d_mix48 \
#             --init runs/demo47/t4t_demo47.pth --drop-path 0 --out runs/demo48
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage26.yaml
SEED: 48
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo48'
