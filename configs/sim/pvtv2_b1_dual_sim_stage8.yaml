# The demo model's eighth stage: fine-tune the seventh (pvtv2_b1_dual_sim_stage7.yaml) for one pass over
# 64000 transparency images it has never seen (15% whole-room views, down from 27%: the close-ups are
# the weaker head). The general head already passes its bar, so it takes a batch of 2 instead of 8
# (DATASET2.BATCH_SIZE): an iteration took 0.45 s instead of stage 7's 0.82 s, and the transparency
# head saw a third more new images than in stage 7 in less time (59 min against 1 h 22 min).
#   t4t sim dataset --format trans10k     --out data/t10k_c8      --train 44000 --val 100 --test 200 --size 128x128 --seed 41
#   t4t sim dataset --format trans10k     --out data/t10k_c7b     --train 10000 --val 100 --test 200 --size 128x128 --seed 35
#   t4t sim dataset --format trans10k     --out data/t10k_room8   --train 4000  --val 100 --test 200 --size 96x128  --seed 43 --room-views 1
#   t4t sim dataset --format trans10k     --out data/t10k_room7b  --train 6000  --val 100 --test 200 --size 96x128  --seed 37 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d8         --train 16000 --val 100 --test 200 --size 128x128 --seed 42
#   t4t sim dataset --format stanford2d3d --out data/s2d          --train 0     --val 100 --test 200 --size 128x128 --seed 12  # the first stage's data/s2d: only its areas 5a/5b are used
#   for s in train validation; do mkdir -p data/t10k_mix8/$s; for d in t10k_c8 t10k_room8 t10k_c7b t10k_room7b; do cp -rl data/$d/$s/. data/t10k_mix8/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix8/$a; cp -rl data/s2d8/$a/. data/s2d_mix8/$a/; done
#   cp -rl data/s2d/area_5a data/s2d/area_5b data/s2d_mix8/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage8.yaml --data-root data/t10k_mix8 --data-root2 data/s2d_mix8 \
#             --init models/demo/t4t_demo.pth --out runs/demo8
# (--init: the shipped stage-7 weights, float16, loaded as float32; runs/demo7/best.pth does as well)
# (64000 + 16000 images, 1 epoch = 8000 iterations; then ship runs/demo8/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
DATASET2:
    BATCH_SIZE: 2
TRAIN:
    EPOCHS: 1
    MODEL_SAVE_DIR: 'runs/demo8'
SOLVER:
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.05
        FACTOR: 0.1
        METHOD: "linear"
