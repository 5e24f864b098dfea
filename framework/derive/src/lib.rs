extern crate proc_macro;
#[proc_macro_derive(Vertex, attributes(vertex))]
pub fn derive_vertex(_i: proc_macro::TokenStream) -> proc_macro::TokenStream {
    proc_macro::TokenStream::new()
}
