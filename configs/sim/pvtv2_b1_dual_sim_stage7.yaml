# The demo model's seventh stage: fine-tune the fifth (pvtv2_b1_dual_sim_stage5.yaml) for one pass over
# scenes it has never seen. Stage 5 gained 8 points from new scenes; a short sixth try at 1e-4
# (1750 iterations) gained nothing, so this stage keeps stage 5's 2e-4 and runs 6000 iterations on
# 48000 + 32000 new images (27% of the transparency head's images are whole-room views).
#   t4t sim dataset --format trans10k     --out data/t10k_c6     --train 9000  --val 100 --test 200 --size 128x128 --seed 25
#   t4t sim dataset --format trans10k     --out data/t10k_room6  --train 5000  --val 100 --test 200 --size 96x128  --seed 27 --room-views 1
#   t4t sim dataset --format trans10k     --out data/t10k_c7     --train 26000 --val 100 --test 200 --size 128x128 --seed 31
#   t4t sim dataset --format trans10k     --out data/t10k_room7  --train 8000  --val 100 --test 200 --size 96x128  --seed 33 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d6        --train 4000  --val 100 --test 200 --size 128x128 --seed 26
#   t4t sim dataset --format stanford2d3d --out data/s2d7        --train 12000 --val 100 --test 200 --size 128x128 --seed 32
#   t4t sim dataset --format stanford2d3d --out data/s2d7b       --train 16000 --val 100 --test 200 --size 128x128 --seed 34
#   for s in train validation; do mkdir -p data/t10k_mix7/$s; for d in t10k_c6 t10k_room6 t10k_c7 t10k_room7; do cp -rl data/$d/$s/. data/t10k_mix7/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix7/$a; cp -rl data/s2d6/$a/. data/s2d7/$a/. data/s2d7b/$a/. data/s2d_mix7/$a/; done
#   cp -rl data/s2d/area_5a data/s2d/area_5b data/s2d_mix7/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage7.yaml --data-root data/t10k_mix7 --data-root2 data/s2d_mix7 \
#             --init runs/demo5/best.pth --out runs/demo7
# (48000 + 32000 images, 1 epoch = 6000 iterations; then ship runs/demo7/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
TRAIN:
    EPOCHS: 1
    MODEL_SAVE_DIR: 'runs/demo7'
SOLVER:
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.05
        FACTOR: 0.1
        METHOD: "linear"
