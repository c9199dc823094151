# The demo model's third stage: fine-tune the second stage (pvtv2_b1_dual_sim_stage2.yaml) with
# 3000 more whole-room views (another seed) beside the close-ups and the first 2000 room views: in the
# walks the head found glass doors and walls but often gave them the wrong glass class.
#   t4t sim dataset --format trans10k --out data/t10k_room2 --train 3000 --val 100 --test 200 --size 96x128 --seed 17 --room-views 1
#   for s in train validation; do mkdir -p data/t10k_mix3/$s; cp -rl data/t10k/$s/. data/t10k_room/$s/. data/t10k_room2/$s/. data/t10k_mix3/$s/; done
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage3.yaml --data-root data/t10k_mix3 --data-root2 data/s2d \
#             --init runs/demo2/best.pth --out runs/demo3
# (9000 + 4000 images, 6 epochs = 6750 iterations; then ship runs/demo3/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
TRAIN:
    EPOCHS: 6
    MODEL_SAVE_DIR: 'runs/demo3'
SOLVER:
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.2
        FACTOR: 0.1
        METHOD: "linear"
