use railstab::*;
fn changes(m: &model::Model, kr: f64, f: &dyn Fn(&mut analysis::Matrices)) -> Vec<(f64, bool)> {
    let v = params::resolve(m, Some("table_3_1"), &[params::Override::Scale("k_ax".into(), kr)]).unwrap();
    let mut out = vec![]; let mut prev = None;
    for i in 1..=300 { let mph = i as f64; let mut mx = analysis::matrices(m, &v, speed::mph_to_fps(mph)); f(&mut mx);
        let c = eigen::eigenvalues(mx.n,&mx.m,&mx.c,&mx.k).unwrap().iter().filter(|e| e.0 > 1e-9 && e.1 > 0.0).count();
        if let Some(p) = prev { if p != c { out.push((mph, c > p)); } } else if c > 0 { out.push((0.0, true)); } prev = Some(c); }
    out
}
fn main() {
    let m = model::find("wheelset_3dof").unwrap();
    let names = ["m","c","k"];
    for mat in 0..3 { for idx in 0..9 { for fac in [0.5, 2.0, -1.0, 0.0] {
        let f = move |mx: &mut analysis::Matrices| { let a = match mat {0=>&mut mx.m,1=>&mut mx.c,_=>&mut mx.k}; a[idx] *= fac; };
        let r: Vec<_> = [0.0015, 0.07, 0.088, 0.15, 1.0].iter().map(|&kr| changes(m, kr, &f)).collect();
        let fmt = |v: &Vec<(f64,bool)>| v.iter().map(|(s,u)| format!("{s}{}", if *u {"U"} else {"S"})).collect::<Vec<_>>().join(",");
        let score = r[1].iter().any(|(s,u)| *u && (*s - 16.0).abs() < 10.0) as i32 + r[0].iter().any(|(s,u)| *u && (*s-138.0).abs() < 20.0) as i32 + r[2].iter().any(|(s,_)| (*s-65.0).abs() < 15.0) as i32;
        if score >= 1 { println!("{}{}{} x{fac}: score {score} | {}", names[mat], idx/3+1, idx%3+1, r.iter().map(fmt).collect::<Vec<_>>().join(" | ")); }
    }}}
}
