runner: {margin: [[[[[[[[0.5]]]]]]]], lr: .inf, nNeg: -1}
data: &a {data_root_dir: *a}
