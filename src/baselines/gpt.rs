//! minGPT as BeT and play-to-policy use it: a linear token embedding plus a learned position
//! embedding, pre-LayerNorm blocks of causal self-attention and a 4× GELU MLP, a final
//! LayerNorm and a bias-free head. Parameter names are minGPT's `state_dict` names
//! (`tok_emb`, `pos_emb`, `blocks.<i>.{ln1,ln2,attn.{key,query,value,proj},mlp.{0,2}}`,
//! `ln_f`, `head`), so `python/baselines_reference.py`'s weights load by name.
//!
//! Weights start as minGPT's `_init_weights`: linear weights N(0, 0.02²), biases zero,
//! LayerNorms one and zero, the position embedding zero; drawn from the generator passed in.
//! Dropout's masks come from the generator passed to `forward` while training (none:
//! evaluation), `crate::learning::random::dropout`.

use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor, nn};

use crate::learning::layers::Linear;
use crate::learning::random::dropout;

/// minGPT's initial weight std.
const INIT_STD: f64 = 0.02;

/// The transformer's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GptShape {
    pub input_dim: i64,
    pub output_dim: i64,
    pub width: i64,
    pub heads: i64,
    pub layers: i64,
    /// The longest sequence (the position embedding's length).
    pub block: i64,
}

#[derive(Debug)]
struct LayerNorm {
    weight: Tensor,
    bias: Tensor,
}

impl LayerNorm {
    fn new(path: &nn::Path, width: i64) -> Self {
        Self {
            weight: path.ones("weight", &[width]),
            bias: path.zeros("bias", &[width]),
        }
    }

    fn forward(&self, x: &Tensor) -> Tensor {
        let width = self.weight.size()[0];
        x.layer_norm([width], Some(&self.weight), Some(&self.bias), 1e-5, false)
    }
}

#[derive(Debug)]
struct Block {
    ln1: LayerNorm,
    ln2: LayerNorm,
    key: Linear,
    query: Linear,
    value: Linear,
    proj: Linear,
    expand: Linear,
    contract: Linear,
    heads: i64,
}

impl Block {
    fn new(path: &nn::Path, width: i64, heads: i64, rng: &mut ChaCha8Rng) -> Self {
        let attn = path / "attn";
        let mlp = path / "mlp";
        let linear = |path: nn::Path, shape: [i64; 2], rng: &mut ChaCha8Rng| {
            Linear::normal(&path, shape, INIT_STD, true, rng)
        };
        Self {
            ln1: LayerNorm::new(&(path / "ln1"), width),
            ln2: LayerNorm::new(&(path / "ln2"), width),
            key: linear(&attn / "key", [width, width], rng),
            query: linear(&attn / "query", [width, width], rng),
            value: linear(&attn / "value", [width, width], rng),
            proj: linear(&attn / "proj", [width, width], rng),
            expand: linear(&mlp / "0", [width, 4 * width], rng),
            contract: linear(&mlp / "2", [4 * width, width], rng),
            heads,
        }
    }

    /// x (B, L, W) → (B, L, W); dropout `p` with masks from `rng` while training.
    fn forward(
        &self,
        x: &Tensor,
        mask: &Tensor,
        p: f64,
        mut rng: Option<&mut ChaCha8Rng>,
    ) -> Tensor {
        let size = x.size();
        let (batch, length, width) = (size[0], size[1], size[2]);
        let head = width / self.heads;
        let normed = self.ln1.forward(x);
        let split = |linear: &Linear| {
            linear
                .forward(&normed)
                .view([batch, length, self.heads, head])
                .transpose(1, 2)
        };
        let (k, q, v) = (split(&self.key), split(&self.query), split(&self.value));
        let attention = dropout(
            &(q.matmul(&k.transpose(-2, -1)) * (1.0 / (head as f64).sqrt()))
                .masked_fill(mask, f64::NEG_INFINITY)
                .softmax(-1, x.kind()),
            p,
            rng.as_deref_mut(),
        );
        let y = attention
            .matmul(&v)
            .transpose(1, 2)
            .contiguous()
            .view([batch, length, width]);
        let x = x + dropout(&self.proj.forward(&y), p, rng.as_deref_mut());
        let hidden = self.expand.forward(&self.ln2.forward(&x)).gelu("none");
        &x + dropout(&self.contract.forward(&hidden), p, rng)
    }
}

/// The transformer.
#[derive(Debug)]
pub struct Gpt {
    tok_emb: Linear,
    pos_emb: Tensor,
    blocks: Vec<Block>,
    ln_f: LayerNorm,
    head: Linear,
    dropout: f64,
}

impl Gpt {
    pub fn new(path: &nn::Path, shape: GptShape, dropout: f64, rng: &mut ChaCha8Rng) -> Self {
        let tok_emb = Linear::normal(
            &(path / "tok_emb"),
            [shape.input_dim, shape.width],
            INIT_STD,
            true,
            rng,
        );
        let pos_emb = path.zeros("pos_emb", &[1, shape.block, shape.width]);
        let blocks = (0..shape.layers)
            .map(|i| Block::new(&(path / "blocks" / i), shape.width, shape.heads, rng))
            .collect();
        Self {
            tok_emb,
            pos_emb,
            blocks,
            ln_f: LayerNorm::new(&(path / "ln_f"), shape.width),
            head: Linear::normal(
                &(path / "head"),
                [shape.width, shape.output_dim],
                INIT_STD,
                false,
                rng,
            ),
            dropout,
        }
    }

    /// tokens (B, L, input_dim), L ≤ block → (B, L, output_dim); position t attends to
    /// positions ≤ t. Dropout only with a generator (training).
    pub fn forward(&self, tokens: &Tensor, mut rng: Option<&mut ChaCha8Rng>) -> Tensor {
        let length = tokens.size()[1];
        // True above the diagonal: the future each position may not see.
        let mask = Tensor::ones([length, length], (Kind::Bool, tokens.device())).triu(1);
        let mut x = dropout(
            &(self.tok_emb.forward(tokens) + self.pos_emb.narrow(1, 0, length)),
            self.dropout,
            rng.as_deref_mut(),
        );
        for block in &self.blocks {
            x = block.forward(&x, &mask, self.dropout, rng.as_deref_mut());
        }
        self.head.forward(&self.ln_f.forward(&x))
    }
}
