# The demo model's tenth stage: fine-tune the ninth (pvtv2_b1_dual_sim_stage9.yaml) for one pass over
# 80000 further transparency images it has never seen (close-ups of seeds 61 and 65, 12.5% whole-room
# views of seed 63) and 16000 general views (seed 62), with stage 9's batches (8 + 2) and learning rate,
# and the hard-pixel loss (SOLVER.OHEM): in a 1000-iteration try from stage 9 on these scenes it beat
# plain cross-entropy on all six test splits it was scored on (+0.1 to +1.4 points).
#   t4t sim dataset --format trans10k     --out data/t10k_c10    --train 54000 --val 100 --test 200 --size 128x128 --seed 61
#   t4t sim dataset --format trans10k     --out data/t10k_c10b   --train 16000 --val 100 --test 200 --size 128x128 --seed 65
#   t4t sim dataset --format trans10k     --out data/t10k_room10 --train 10000 --val 100 --test 200 --size 96x128  --seed 63 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d10       --train 16000 --val 100 --test 200 --size 128x128 --seed 62
#   t4t sim dataset --format stanford2d3d --out data/s2d         --train 0     --val 100 --test 200 --size 128x128 --seed 12  # the first stage's data/s2d: only its areas 5a/5b are used
#   for s in train validation; do mkdir -p data/t10k_mix10/$s; for d in t10k_c10 t10k_room10; do cp -rl data/$d/$s/. data/t10k_mix10/$s/; done; done
#   cp -rl data/t10k_c10b/train/. data/t10k_mix10/train/
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix10/$a; cp -rl data/s2d10/$a/. data/s2d_mix10/$a/; done
#   cp -rl data/s2d/area_5a data/s2d/area_5b data/s2d_mix10/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage10.yaml --data-root data/t10k_mix10 --data-root2 data/s2d_mix10 \
#             --init models/demo/t4t_demo.pth --out runs/demo10
# (--init: the shipped stage-9 weights, float16, loaded as float32)
# (80000 + 16000 images, 1 epoch = 10000 iterations; then ship runs/demo10/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
DATASET2:
    BATCH_SIZE: 2
TRAIN:
    EPOCHS: 1
    MODEL_SAVE_DIR: 'runs/demo10'
SOLVER:
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.05
        FACTOR: 0.1
        METHOD: "linear"
    OHEM: True
