//! Benchmark (not a test): stiffness matrix of an n×n×n block of linear-elastic 8-node
//! hexahedra (2×2×2 Gauss, E = 1, ν = 0.3, unit element edge), 3 dofs per node, bottom face
//! fixed; assembly with each strategy, then faer symbolic + numeric LLᵀ + solve, compared with
//! CHOLMOD (run as the C program bench/cholmod_factor.c on the same matrix).
//!
//! Run through `bench/factor_block.sh`, which builds the C helpers. Arguments:
//! `factor_block [--sizes 10,20,30] [--threads 1] [--cholmod PATH] [--metis PATH]
//! [--orderings amd,node-amd,metis] [--assembly]`.

use std::io::Write;
use std::process::Command;
use std::time::Instant;
use tread::analysis::assembly::{Assembler, AssemblyStrategy};
use tread::analysis::sparsity::{AssemblyPlan, ElementDofTable, PatternKind, CONSTRAINED_DOF};
use tread::solve::linear::{
    FillOrdering, KernelChoice, SolverOptions, SymmetricFactorization, SymmetricSolver,
};

/// Element stiffness of a unit cube hex8, `K = Σ_gp Bᵀ D B det J w` (Hughes, *The Finite
/// Element Method*, §3.5), column-major 24×24, node order (±1,±1,±1) lexicographic in
/// (x fastest, then y, then z) to match the mesh numbering below.
#[allow(clippy::needless_range_loop)] // the elasticity matrix is written by its indices
fn hex8_stiffness(young: f64, poisson: f64) -> Vec<f64> {
    let lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
    let mu = young / (2.0 * (1.0 + poisson));
    let mut d = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            d[i][j] = lambda;
        }
        d[i][i] = lambda + 2.0 * mu;
        d[i + 3][i + 3] = mu;
    }
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|a| {
            [
                if a & 1 == 1 { 1.0 } else { -1.0 },
                if a & 2 == 2 { 1.0 } else { -1.0 },
                if a & 4 == 4 { 1.0 } else { -1.0 },
            ]
        })
        .collect();
    let g = 1.0 / 3f64.sqrt();
    let half_edge = 0.5; // element edge 1 → J = I/2, det J = 1/8
    let mut k = vec![0.0; 24 * 24];
    for gp in 0..8 {
        let xi = [corners[gp][0] * g, corners[gp][1] * g, corners[gp][2] * g];
        let mut b = [[0.0; 24]; 6];
        for (a, c) in corners.iter().enumerate() {
            let dn = [
                0.125 * c[0] * (1.0 + c[1] * xi[1]) * (1.0 + c[2] * xi[2]) / half_edge,
                0.125 * c[1] * (1.0 + c[0] * xi[0]) * (1.0 + c[2] * xi[2]) / half_edge,
                0.125 * c[2] * (1.0 + c[0] * xi[0]) * (1.0 + c[1] * xi[1]) / half_edge,
            ];
            let col = 3 * a;
            b[0][col] = dn[0];
            b[1][col + 1] = dn[1];
            b[2][col + 2] = dn[2];
            b[3][col] = dn[1];
            b[3][col + 1] = dn[0];
            b[4][col + 1] = dn[2];
            b[4][col + 2] = dn[1];
            b[5][col] = dn[2];
            b[5][col + 2] = dn[0];
        }
        let det_j = half_edge.powi(3);
        for p in 0..24 {
            for q in 0..24 {
                let mut s = 0.0;
                for i in 0..6 {
                    for j in 0..6 {
                        s += b[i][p] * d[i][j] * b[j][q];
                    }
                }
                k[p + 24 * q] += s * det_j;
            }
        }
    }
    k
}

/// Element dof table of the n³ block; nodes with z = 0 are fixed. Free nodes are numbered in
/// mesh order, 3 consecutive dofs each.
fn block_mesh(n: usize) -> (ElementDofTable, usize) {
    let m = n + 1;
    let mut dof_of_node = vec![u32::MAX; m * m * m];
    let mut next = 0u32;
    for k in 1..m {
        for j in 0..m {
            for i in 0..m {
                dof_of_node[i + m * (j + m * k)] = next;
                next += 3;
            }
        }
    }
    let mut table = ElementDofTable::new();
    let mut dofs = [0u32; 24];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                for a in 0..8 {
                    let node =
                        (i + (a & 1)) + m * ((j + ((a >> 1) & 1)) + m * (k + ((a >> 2) & 1)));
                    for c in 0..3 {
                        dofs[3 * a + c] = match dof_of_node[node] {
                            u32::MAX => CONSTRAINED_DOF,
                            first => first + c as u32,
                        };
                    }
                }
                table.push(&dofs);
            }
        }
    }
    (table, next as usize)
}

fn write_matrix(path: &str, plan: &AssemblyPlan, values: &[f64]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    let p = &plan.pattern;
    out.write_all(&(p.dof_count() as i64).to_le_bytes())?;
    out.write_all(&(p.stored_entries() as i64).to_le_bytes())?;
    for &c in p.col_ptr() {
        out.write_all(&(c as i32).to_le_bytes())?;
    }
    for &r in p.row_idx() {
        out.write_all(&(r as i32).to_le_bytes())?;
    }
    for &v in values {
        out.write_all(&v.to_le_bytes())?;
    }
    out.flush()
}

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let sizes: Vec<usize> = arg(&args, "--sizes")
        .unwrap_or_else(|| "10,20,30,40".into())
        .split(',')
        .map(|s| s.parse())
        .collect::<Result<_, _>>()?;
    let threads: usize = arg(&args, "--threads")
        .unwrap_or_else(|| "1".into())
        .parse()?;
    let cholmod = arg(&args, "--cholmod");
    let metis = arg(&args, "--metis");
    let orderings: Vec<String> = arg(&args, "--orderings")
        .unwrap_or_else(|| "amd,node-amd,metis".into())
        .split(',')
        .map(String::from)
        .collect();
    let kernel = match arg(&args, "--kernel").as_deref() {
        Some("simplicial") => KernelChoice::Simplicial,
        Some("auto") => KernelChoice::Auto,
        _ => KernelChoice::Supernodal,
    };
    let time_assembly = args.iter().any(|a| a == "--assembly");
    let par = if threads <= 1 {
        faer::Par::Seq
    } else {
        faer::Par::rayon(threads)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let element_matrix = hex8_stiffness(1.0, 0.3);
    let scratch = std::env::temp_dir().join(format!("factor_block_{}", std::process::id()));
    let matrix_file = scratch.with_extension("bin").to_string_lossy().into_owned();
    let order_file = scratch
        .with_extension("order")
        .to_string_lossy()
        .into_owned();

    println!("threads = {threads}, faer kernel = {kernel:?}");
    println!(
        "{:>3} {:>8} {:>10} | {:<9} {:>11} {:>9} {:>7} | {:>19} {:>9} {:>8} {:>7} | {:>6}",
        "n",
        "dofs",
        "nnz(A)",
        "ordering",
        "nnz(L)",
        "symbolic",
        "numeric",
        "CHOLMOD lnz/stored",
        "analyze",
        "factor",
        "solve",
        "ratio"
    );
    for &n in &sizes {
        let t = Instant::now();
        let (table, dof_count) = block_mesh(n);
        let plan = AssemblyPlan::build(table, dof_count, PatternKind::SymmetricLower)?;
        let pattern_s = t.elapsed().as_secs_f64();
        let routine = |_e: usize, m: &mut [f64], v: &mut [f64]| -> Result<(), std::io::Error> {
            m.copy_from_slice(&element_matrix);
            v.fill(1.0);
            Ok(())
        };
        let mut values = vec![0.0; plan.pattern.stored_entries()];
        let mut rhs = vec![0.0; dof_count];
        if time_assembly {
            for strategy in [
                AssemblyStrategy::Serial,
                AssemblyStrategy::Coloured,
                AssemblyStrategy::ThreadLocal,
            ] {
                let assembler = Assembler::new(&plan, strategy);
                let mut best = f64::INFINITY;
                for _ in 0..3 {
                    values.fill(0.0);
                    rhs.fill(0.0);
                    let t = Instant::now();
                    pool.install(|| {
                        assembler.assemble(&plan, Some(&mut values), &mut rhs, routine)
                    })?;
                    best = best.min(t.elapsed().as_secs_f64());
                }
                eprintln!(
                    "n={n} assembly {strategy:?} on {threads} thread(s): {best:.4} s \
                     (pattern+scatter build {pattern_s:.3} s, scatter {} MB)",
                    plan.scatter.memory_bytes() >> 20
                );
            }
        }
        values.fill(0.0);
        rhs.fill(0.0);
        Assembler::new(&plan, AssemblyStrategy::Serial).assemble(
            &plan,
            Some(&mut values),
            &mut rhs,
            routine,
        )?;
        let cholmod_result = match (&cholmod, orderings.iter().any(|o| o != "none")) {
            (Some(exe), _) => {
                write_matrix(&matrix_file, &plan, &values)?;
                let out = Command::new(exe)
                    .args([&matrix_file, "metis"])
                    .env("OPENBLAS_NUM_THREADS", threads.to_string())
                    .env("OMP_NUM_THREADS", threads.to_string())
                    .output()?;
                let text = String::from_utf8_lossy(&out.stdout).into_owned();
                let f: Vec<String> = text.split_whitespace().map(String::from).collect();
                (f.len() >= 6).then_some(f)
            }
            _ => None,
        };
        for ordering_name in &orderings {
            let ordering = match ordering_name.as_str() {
                "amd" => FillOrdering::Amd,
                "node-amd" => FillOrdering::NodeAmd,
                "node-nd" => FillOrdering::NodeNestedDissection,
                "metis" => {
                    let Some(exe) = &metis else { continue };
                    if cholmod.is_none() {
                        write_matrix(&matrix_file, &plan, &values)?;
                    }
                    let out = Command::new(exe)
                        .args([&matrix_file, &order_file])
                        .output()?;
                    if !out.status.success() {
                        eprintln!(
                            "metis helper failed: {}",
                            String::from_utf8_lossy(&out.stderr)
                        );
                        continue;
                    }
                    let bytes = std::fs::read(&order_file)?;
                    let mut order = Vec::with_capacity(dof_count);
                    for node in bytes.chunks_exact(4) {
                        let node = u32::from_le_bytes([node[0], node[1], node[2], node[3]]);
                        order.extend(3 * node..3 * node + 3);
                    }
                    FillOrdering::Custom(order)
                }
                _ => continue,
            };
            let options = SolverOptions {
                ordering,
                kernel,
                parallelism: par,
                ..Default::default()
            };
            let t = Instant::now();
            let mut solver = SymmetricSolver::analyze(&plan.pattern, options)?;
            let symbolic_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            solver.factor(&plan.pattern, &values, SymmetricFactorization::Llt)?;
            let numeric_s = t.elapsed().as_secs_f64();
            let mut x = rhs.clone();
            let t = Instant::now();
            solver.solve_in_place(&mut x)?;
            let solve_s = t.elapsed().as_secs_f64();
            let (c_l, c_an, c_fa, ratio) = match &cholmod_result {
                Some(f) => {
                    let factor: f64 = f[2].parse().unwrap_or(f64::NAN);
                    (
                        match f.get(6) {
                            Some(stored) => format!("{}/{stored}", f[4]),
                            None => f[4].clone(),
                        },
                        f[1].clone(),
                        f[2].clone(),
                        format!("{:.2}", numeric_s / factor),
                    )
                }
                None => ("-".into(), "-".into(), "-".into(), "-".into()),
            };
            println!(
                "{n:>3} {dof_count:>8} {:>10} | {ordering_name:<9} {:>11} {symbolic_s:>9.3} {numeric_s:>7.3} | {c_l:>19} {c_an:>9} {c_fa:>8} {:>7} | {ratio:>6}  (faer solve {solve_s:.3})",
                plan.pattern.stored_entries(),
                solver.factor_entries(),
                cholmod_result.as_ref().map_or("-", |f| f[3].as_str()),
            );
        }
    }
    let _ = std::fs::remove_file(&matrix_file);
    let _ = std::fs::remove_file(&order_file);
    Ok(())
}
