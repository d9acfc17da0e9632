data:
  data_root_dir: /data/nuscenes
  database_path: ./data/bs_db.npy
  train_query_path: ./data/bs_train_query.npy
  test_query_path: ./data/bs_test_query.npy
  val_query_path: ./data/bs_val_query.npy
  info_path: ./data/nuscenes_infos.pkl
runner:
  resize: [256, 704]
  nNeg: 6
  nNegSample: 1000
  nonTrivPosDistThres: 9
  posDistThr: 18
  margin: 0.5
  lr: 0.00001
  step_size: 1
  gamma: 0.5
  num_epochs: 120
  num_workers_train: 4
  num_workers_test: 4
  resume_path: ~
  resume_scheduler: false
  ckpt_dir: ./ckpt
  log: true
