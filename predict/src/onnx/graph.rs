//! A small builder of ONNX graphs (the protobuf types of `tract_onnx::pb`):
//! named initializers, nodes with fresh output names, and the model around them.

use tract_onnx::pb::{
    AttributeProto, GraphProto, ModelProto, NodeProto, OperatorSetIdProto, TensorProto,
    TensorShapeProto, TypeProto, ValueInfoProto, attribute_proto::AttributeType,
    tensor_proto::DataType, tensor_shape_proto, type_proto,
};

/// The ONNX IR version written (that of opset 13).
const IR_VERSION: i64 = 7;

/// A graph under construction.
#[derive(Default)]
pub(super) struct Graph {
    nodes: Vec<NodeProto>,
    initializers: Vec<TensorProto>,
    names: usize,
}

/// A dimension of a declared shape: a size, or a named symbolic one.
pub(super) enum Dim {
    Fixed(usize),
    Named(&'static str),
}

impl Graph {
    fn fresh(&mut self, hint: &str) -> String {
        self.names += 1;
        format!("{hint}_{}", self.names)
    }

    /// A float32 initializer of shape `dims`.
    pub(super) fn floats(&mut self, dims: &[usize], data: Vec<f32>) -> String {
        debug_assert_eq!(dims.iter().product::<usize>(), data.len());
        let name = self.fresh("const");
        self.initializers.push(TensorProto {
            dims: dims.iter().map(|&d| d as i64).collect(),
            data_type: DataType::Float as i32,
            float_data: data,
            name: name.clone(),
            ..TensorProto::default()
        });
        name
    }

    /// A 1-D int64 initializer.
    pub(super) fn ints(&mut self, data: &[i64]) -> String {
        let name = self.fresh("ints");
        self.initializers.push(TensorProto {
            dims: vec![data.len() as i64],
            data_type: DataType::Int64 as i32,
            int64_data: data.to_vec(),
            name: name.clone(),
            ..TensorProto::default()
        });
        name
    }

    /// A node `op` of `inputs` with `attributes`; returns its output.
    pub(super) fn op(
        &mut self,
        op: &str,
        inputs: &[&str],
        attributes: Vec<AttributeProto>,
    ) -> String {
        let output = self.fresh(&op.to_lowercase());
        self.nodes.push(NodeProto {
            input: inputs.iter().map(|&s| s.to_owned()).collect(),
            output: vec![output.clone()],
            name: output.clone(),
            op_type: op.to_owned(),
            attribute: attributes,
            ..NodeProto::default()
        });
        output
    }

    /// `op` of two inputs, no attributes.
    pub(super) fn binary(&mut self, op: &str, a: &str, b: &str) -> String {
        self.op(op, &[a, b], Vec::new())
    }

    /// `x[start..end]` along `axis`.
    pub(super) fn slice(&mut self, x: &str, axis: i64, start: i64, end: i64) -> String {
        let (s, e, a) = (self.ints(&[start]), self.ints(&[end]), self.ints(&[axis]));
        self.op("Slice", &[x, &s, &e, &a], Vec::new())
    }

    /// `x` reshaped to `shape` (`-1`: inferred).
    pub(super) fn reshape(&mut self, x: &str, shape: &[i64]) -> String {
        let s = self.ints(shape);
        self.op("Reshape", &[x, &s], Vec::new())
    }

    /// `inputs` concatenated along `axis`.
    pub(super) fn concat(&mut self, inputs: &[&str], axis: i64) -> String {
        self.op("Concat", inputs, vec![int_attribute("axis", axis)])
    }

    /// The model of this graph, from `input` to `output` (float32 both).
    pub(super) fn model(
        self,
        (input, input_dims): (&str, &[Dim]),
        (output, output_dims): (&str, &[Dim]),
        doc: &str,
        opset: i64,
    ) -> ModelProto {
        let graph = GraphProto {
            node: self.nodes,
            name: "oodwatch".into(),
            initializer: self.initializers,
            input: vec![value_info(input, input_dims)],
            output: vec![value_info(output, output_dims)],
            ..GraphProto::default()
        };
        ModelProto {
            ir_version: IR_VERSION,
            opset_import: vec![OperatorSetIdProto {
                domain: String::new(),
                version: opset,
            }],
            producer_name: "oodwatch".into(),
            producer_version: env!("CARGO_PKG_VERSION").into(),
            doc_string: doc.into(),
            graph: Some(graph),
            ..ModelProto::default()
        }
    }
}

/// An integer attribute.
pub(super) fn int_attribute(name: &str, value: i64) -> AttributeProto {
    AttributeProto {
        name: name.into(),
        r#type: AttributeType::Int as i32,
        i: value,
        ..AttributeProto::default()
    }
}

/// An integer-list attribute.
pub(super) fn ints_attribute(name: &str, values: &[i64]) -> AttributeProto {
    AttributeProto {
        name: name.into(),
        r#type: AttributeType::Ints as i32,
        ints: values.to_vec(),
        ..AttributeProto::default()
    }
}

fn value_info(name: &str, dims: &[Dim]) -> ValueInfoProto {
    let dim = dims
        .iter()
        .map(|d| tensor_shape_proto::Dimension {
            value: Some(match d {
                Dim::Fixed(n) => tensor_shape_proto::dimension::Value::DimValue(*n as i64),
                Dim::Named(s) => tensor_shape_proto::dimension::Value::DimParam((*s).into()),
            }),
            ..tensor_shape_proto::Dimension::default()
        })
        .collect();
    ValueInfoProto {
        name: name.into(),
        r#type: Some(TypeProto {
            value: Some(type_proto::Value::TensorType(type_proto::Tensor {
                elem_type: DataType::Float as i32,
                shape: Some(TensorShapeProto { dim }),
            })),
            ..TypeProto::default()
        }),
        ..ValueInfoProto::default()
    }
}
