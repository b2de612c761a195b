//! The clustering: bodies whose stencil boxes overlap are united (union–find over a sweep by
//! first row), and each cluster is given a task (module docs of [`super`]).

use super::{ClusterScratch, TASK_ROWS};

fn find(parent: &mut [u32], mut a: usize) -> usize {
    while parent[a] as usize != a {
        let p = parent[a] as usize;
        parent[a] = parent[p];
        a = p;
    }
    a
}

fn union_box(a: Option<[usize; 4]>, b: Option<[usize; 4]>) -> Option<[usize; 4]> {
    match (a, b) {
        (None, x) | (x, None) => x,
        (Some(a), Some(b)) => Some([
            a[0].min(b[0]),
            a[1].max(b[1]),
            a[2].min(b[2]),
            a[3].max(b[3]),
        ]),
    }
}

/// The clusters and tasks of the bodies whose stencil boxes are in `cs.boxes`: fills
/// `task_of`, `order` and `ranges`, and records what the split was made for.
pub(super) fn split(cs: &mut ClusterScratch, markers: &crate::markers::Markers, tasks: usize) {
    let bodies = markers.ranges.len();
    let rest = tasks;
    let slot = |t: usize| {
        if t == rest {
            tasks
        } else if t.is_multiple_of(2) {
            t / 2
        } else {
            tasks.div_ceil(2) + t / 2
        }
    };
    // Clusters: sweep over the bodies sorted by first row, uniting overlapping boxes.
    cs.parent.clear();
    cs.parent.extend(0..bodies as u32);
    cs.sorted.clear();
    cs.sorted
        .extend((0..bodies as u32).filter(|&b| cs.boxes[b as usize].is_some()));
    let boxes = &cs.boxes;
    cs.sorted
        .sort_unstable_by_key(|&b| (boxes[b as usize].map_or(0, |x| x[2]), b));
    for (p, &a) in cs.sorted.iter().enumerate() {
        let ba = cs.boxes[a as usize].expect("sorted bodies have boxes");
        for &b in &cs.sorted[p + 1..] {
            let bb = cs.boxes[b as usize].expect("sorted bodies have boxes");
            if bb[2] > ba[3] {
                break;
            }
            if bb[0] <= ba[1] && ba[0] <= bb[1] {
                let (ra, rb) = (
                    find(&mut cs.parent, a as usize),
                    find(&mut cs.parent, b as usize),
                );
                if ra != rb {
                    let (lo, hi) = (ra.min(rb), ra.max(rb));
                    cs.parent[hi] = lo as u32;
                }
            }
        }
    }
    cs.cluster_box.clear();
    cs.cluster_box.resize(bodies, None);
    for b in 0..bodies {
        let r = find(&mut cs.parent, b);
        cs.cluster_box[r] = union_box(cs.cluster_box[r], cs.boxes[b]);
    }
    // Tasks.
    cs.task_of.clear();
    for b in 0..bodies {
        let r = find(&mut cs.parent, b);
        let t = match cs.cluster_box[r] {
            Some([_, _, j_lo, j_hi]) => {
                let t = j_lo / TASK_ROWS;
                if j_hi < (t + 2) * TASK_ROWS { t } else { rest }
            }
            None => rest,
        };
        cs.task_of.push(t);
    }
    // Markers in task order: even tasks, odd tasks, the rest; bodies ascending within a task.
    let mut starts = vec![0usize; tasks + 2];
    for (b, r) in markers.ranges.iter().enumerate() {
        starts[slot(cs.task_of[b]) + 1] += r.len();
    }
    for s in 0..=tasks {
        starts[s + 1] += starts[s];
    }
    let n = markers.len();
    cs.order.resize(n, 0);
    let mut fill = starts.clone();
    for (b, r) in markers.ranges.iter().enumerate() {
        let s = slot(cs.task_of[b]);
        for k in r.clone() {
            cs.order[fill[s]] = k as u32;
            fill[s] += 1;
        }
    }
    cs.ranges.clear();
    for s in 0..=tasks {
        cs.ranges.push(starts[s]..starts[s + 1]);
    }
    cs.split_boxes.clone_from(&cs.boxes);
    cs.split_markers = n;
    cs.split_tasks = tasks;
}
