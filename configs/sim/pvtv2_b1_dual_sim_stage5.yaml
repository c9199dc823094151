# The demo model's fifth stage: fine-tune the fourth stage (pvtv2_b1_dual_sim_stage4.yaml) on four times
# as many scenes. After stage 4 the transparency head scored 79.7% mIoU on its own training close-ups
# but 65.5% on unseen ones: it had learnt those 4000 scenes more than the world, so this stage adds
# 16000 new close-ups, 4000 new room views and 8000 new general-head views (all new seeds).
#   t4t sim dataset --format trans10k     --out data/t10k_c5    --train 16000 --val 100 --test 200 --size 128x128 --seed 21
#   t4t sim dataset --format trans10k     --out data/t10k_room5 --train 4000  --val 100 --test 200 --size 96x128  --seed 23 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d5       --train 8000  --val 100 --test 200 --size 128x128 --seed 22
#   for s in train validation; do mkdir -p data/t10k_mix5/$s; for d in t10k t10k_room t10k_room2 t10k_room3 t10k_c5 t10k_room5; do cp -rl data/$d/$s/. data/t10k_mix5/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix5/$a; cp -rl data/s2d/$a/. data/s2d5/$a/. data/s2d_mix5/$a/; done
#   cp -rl data/s2d/area_5a data/s2d/area_5b data/s2d_mix5/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage5.yaml --data-root data/t10k_mix5 --data-root2 data/s2d_mix5 \
#             --init runs/demo4/best.pth --out runs/demo5
# (32000 + 12000 images, 2 epochs = 8000 iterations; then ship runs/demo5/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
TRAIN:
    EPOCHS: 2
    MODEL_SAVE_DIR: 'runs/demo5'
SOLVER:
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.05
        FACTOR: 0.1
        METHOD: "linear"
